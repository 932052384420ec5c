# BD-rate (VCEG-M33, the bench's method: cubic fit of log-rate in RGB PSNR,
# over the overlapping PSNR interval) of each "ours" curve given against the
# peers' points of the peers' CSVs (mm_rd_bench output; the renders are the
# same: mmscene is deterministic).
#   python3 bd_table.py PEERS.csv [PEERS2.csv ...] -- NAME=OURS.csv [NAME=OURS.csv ...]
import collections, csv, sys
import numpy as np

def points(path, codecs):
    d = collections.defaultdict(list)
    for r in csv.DictReader(open(path)):
        if r['record'] == 'point' and r['codec'] in codecs:
            d[(r['path'], r['codec'])].append((float(r['bytes']), float(r['psnr_db'])))
    return d

def bd(ref, test):
    r1, p1 = np.log([b for b, _ in ref]), [p for _, p in ref]
    r2, p2 = np.log([b for b, _ in test]), [p for _, p in test]
    lo, hi = max(min(p1), min(p2)), min(max(p1), max(p2))
    if hi <= lo:
        return None
    c1, c2 = np.polyfit(p1, r1, 3), np.polyfit(p2, r2, 3)
    i1 = np.polyval(np.polyint(c1), hi) - np.polyval(np.polyint(c1), lo)
    i2 = np.polyval(np.polyint(c2), hi) - np.polyval(np.polyint(c2), lo)
    return 100 * (np.exp((i2 - i1) / (hi - lo)) - 1), lo, hi

sep = sys.argv.index('--')
peers = {}
for f in sys.argv[1:sep]:
    for k, v in points(f, {'x265', 'x264', 'aom'}).items():
        peers.setdefault(k, v)
ours = [(a.split('=', 1)[0], points(a.split('=', 1)[1], {'ours'})) for a in sys.argv[sep + 1:]]
print('| path | peer | ' + ' | '.join(n for n, _ in ours) + ' |')
print('|---|---|' + '---|' * len(ours))
for p in ['slide', 'orbit', 'dolly', 'pan', 'walk']:
    for peer in ('x265', 'x264', 'aom'):
        if (p, peer) not in peers:
            continue
        cells = []
        for _, o in ours:
            if (p, 'ours') not in o:
                cells.append('-')
                continue
            r = bd(peers[(p, peer)], o[(p, 'ours')])
            cells.append('no overlap' if r is None else f'{r[0]:+.1f} % [{r[1]:.1f}, {r[2]:.1f}]')
        print(f'| {p} | {peer} | ' + ' | '.join(cells) + ' |')
