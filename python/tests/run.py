"""ctest python_module: pytest over python/tests, or 77 (skipped) when this
Python lacks numpy or pytest (scripts/install-deps installs python3-numpy
and python3-pytest)."""
import os
import sys

missing = []
for name in ("numpy", "pytest"):
    try:
        __import__(name)
    except ImportError:
        missing.append(name)
if missing:
    print(f"python_module: skipped: {sys.executable} has no {' or '.join(missing)} "
          "(apt-get install python3-numpy python3-pytest)")
    sys.exit(77)

import pytest  # noqa: E402

# No .pytest_cache in the source tree.
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", os.path.dirname(os.path.abspath(__file__))] + sys.argv[1:]))
