# The variant tables of README.md from variants.csv: each run's bytes against
# the 1/4 px, threshold 1 curve of the same path at its PSNR (log-rate
# interpolated linearly between that curve's neighbouring points; below its
# lowest point, extended along its lowest segment).
#   python3 variant_table.py [variants.csv]
import collections, csv, math, sys
R = collections.defaultdict(dict)  # (path, step, threshold) -> quality -> (bytes, psnr)
for r in csv.DictReader(open(sys.argv[1] if len(sys.argv) > 1 else 'variants.csv')):
    R[(r['path'], float(r['step_px']), float(r['threshold_px']))][int(r['quality'])] = (int(r['bytes']), float(r['psnr_db']))
def base_bytes(path, psnr):
    b = sorted((p, math.log(n)) for n, p in R[(path, 0.25, 1.0)].values())
    i = min(max(next((k for k, (p, _) in enumerate(b) if p >= psnr), len(b)), 1), len(b) - 1)
    (p0, l0), (p1, l1) = b[i - 1], b[i]
    return math.exp(l0 + (psnr - p0) / (p1 - p0) * (l1 - l0))
for path in sorted({k[0] for k in R}):
    qs = sorted({q for k, v in R.items() if k[0] == path for q in v})
    print(f'\n{path}: bytes at equal PSNR against 1/4 px, threshold 1 (the run\'s PSNR in dB)\n')
    print('| step px | threshold px | ' + ' | '.join(f'q{q}' for q in qs) + ' |')
    print('|---|---|' + '---|' * len(qs))
    for st, th in sorted(k[1:] for k in R if k[0] == path):
        v = R[(path, st, th)]
        cells = [f'{100 * (v[q][0] / base_bytes(path, v[q][1]) - 1):+.1f} % ({v[q][1]:.2f})' if q in v else '-' for q in qs]
        print(f'| {st:g} | {th:g} | ' + ' | '.join(cells) + ' |')
