import csv, sys, numpy as np, collections
def points(path, codecs):
    d = collections.defaultdict(list)
    for r in csv.DictReader(open(path)):
        if r['record'] == 'point' and r['codec'] in codecs:
            d[(r['path'], r['codec'])].append((float(r['bytes']), float(r['psnr_db'])))
    return d
def bd(ref, test):
    r1 = np.log([b for b, _ in ref]); p1 = [p for _, p in ref]
    r2 = np.log([b for b, _ in test]); p2 = [p for _, p in test]
    lo, hi = max(min(p1), min(p2)), min(max(p1), max(p2))
    if hi <= lo: return None
    c1, c2 = np.polyfit(p1, r1, 3), np.polyfit(p2, r2, 3)
    i1 = np.polyval(np.polyint(c1), hi) - np.polyval(np.polyint(c1), lo)
    i2 = np.polyval(np.polyint(c2), hi) - np.polyval(np.polyint(c2), lo)
    return 100 * (np.exp((i2 - i1) / (hi - lo)) - 1)
before, mid, peers_csv, new = sys.argv[1:5]
B, M, P, N = points(before, {'ours'}), points(mid, {'ours'}), points(peers_csv, {'x265','x264','aom'}), points(new, {'ours'})
f = lambda v: 'no overlap' if v is None else f"{v:+.1f} %"
print("| path | peer | before issue 16 (1.x) | 2.0 (2026-12-18) | 2.1 (today) |")
print("|---|---|---|---|---|")
for p in ['slide','orbit','dolly','pan','walk']:
    for peer in ('x265','x264','aom'):
        if (p, peer) not in P or (p,'ours') not in N: continue
        print(f"| {p} | {peer} | {f(bd(P[(p,peer)], B[(p,'ours')])) if (p,'ours') in B else '-'} | {f(bd(P[(p,peer)], M[(p,'ours')]))} | {f(bd(P[(p,peer)], N[(p,'ours')]))} |")
