#!/usr/bin/env bash
# Default-settings encodes with the new tools on the baseline's renders.
bin=/tmp/new_bin
out=/tmp/summary_after; mkdir -p $out
for ss in ss1 ss3; do for p in slide orbit dolly pan walk; do
  if [ $ss = ss1 ]; then scene=/tmp/rd_before/work/ss1/$p/scene; else scene=/tmp/rd_after/work/ss3/$p/scene; fi
  [ -f $scene/transforms.json ] || continue
  s=$(nice -n 5 $bin/mmenc $scene/transforms.json -o $out/${p}_$ss.mmv 2>&1 | tail -1)
  q=$(nice -n 5 $bin/mmdec $out/${p}_$ss.mmv --psnr $scene/transforms.json 2>&1 | tail -1)
  echo "${p}_$ss | $s | $q"
done; done
s=$(nice -n 5 $bin/mmenc /tmp/blender_orbit/transforms.json -o $out/blender.mmv 2>&1 | tail -1)
q=$(nice -n 5 $bin/mmdec $out/blender.mmv --psnr /tmp/blender_orbit/transforms.json 2>&1 | tail -1)
echo "blender_orbit | $s | $q"
