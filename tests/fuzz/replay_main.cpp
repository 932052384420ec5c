// Runs a fuzz target's LLVMFuzzerTestOneInput on every file named on the
// command line or found (recursively) in a named directory, so the targets
// build without libFuzzer and run as ctests over the seed corpus and the
// regressions (as dav1d's tests/libfuzzer/main.c). Each input gets its own
// exactly-sized heap buffer, so sanitizers see over-reads. A crash fails the
// run; files and directories whose names start with '.' are skipped.
//   <target>_replay FILE_OR_DIR...
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

bool hidden(const fs::path& p) {
  return p.filename().string().rfind('.', 0) == 0;
}

// Replays one file; false if it cannot be read.
bool replay(const fs::path& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return false;
  std::unique_ptr<std::uint8_t[]> data(new std::uint8_t[size]);
  if (!in.read(reinterpret_cast<char*>(data.get()), std::streamsize(size))) return false;
  LLVMFuzzerTestOneInput(data.get(), std::size_t(size));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    if (fs::is_directory(arg)) {
      std::vector<fs::path> found;
      for (auto it = fs::recursive_directory_iterator(arg); it != fs::recursive_directory_iterator(); ++it) {
        if (hidden(it->path())) {
          if (it->is_directory()) it.disable_recursion_pending();
          continue;
        }
        if (it->is_regular_file()) found.push_back(it->path());
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or directory: %s\n", argv[0], argv[i]);
      return 2;
    }
  }
  for (const fs::path& f : files) {
    if (!replay(f)) {
      std::fprintf(stderr, "%s: cannot read %s\n", argv[0], f.c_str());
      return 2;
    }
  }
  std::printf("%s: %zu inputs replayed\n", argv[0], files.size());
  return 0;
}
