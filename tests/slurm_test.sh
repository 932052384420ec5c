#!/usr/bin/env bash
# scripts/mm-slurm-encode on a real one-node Slurm cluster started here:
# Debian's slurmctld and slurmd configured in WORK_DIR (AuthType=auth/none,
# which Slurm 22.05 still has, so no munge key), free local ports, every
# daemon stopped on exit. A small mmscene walk is encoded as a job array of
# segments joined and verified by the dependent job; the joined stream must be
# byte-identical to the same segments encoded locally (mmenc --frames per
# segment + mmcat) and to mmenc --jobs 2. Then a re-submission must skip what
# is done, and a task whose mmenc fails once must be retried.
# Usage: slurm_test.sh BIN_DIR WORK_DIR SOURCE_DIR. Exit 77 (skipped) without Slurm.
set -euo pipefail
bin=$(realpath "$1")
work=$(realpath -m "$2")
src=$(realpath "$3")
script="$src/scripts/mm-slurm-encode"
fail() { echo "FAIL: $*" >&2; exit 1; }
for tool in slurmctld slurmd sbatch squeue sinfo scancel; do
  command -v "$tool" > /dev/null 2>&1 || PATH="$PATH:/usr/sbin:/sbin"
  command -v "$tool" > /dev/null 2>&1 || { echo "$tool not installed (Debian: slurm-wlm): skipped"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurmd must run as root here: skipped"; exit 77; }
[ -f /usr/lib/x86_64-linux-gnu/slurm-wlm/auth_none.so ] || ls /usr/lib/*/slurm*/auth_none.so > /dev/null 2>&1 ||
  { echo "Slurm without auth/none: skipped"; exit 77; }
started=$(date +%s)

rm -rf "$work" && mkdir -p "$work" && cd "$work"
cluster="$work/cluster"
mkdir -p "$cluster/state" "$cluster/spool" "$cluster/log"
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port) slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))
host=$(hostname -s)
node="mmnode$$"
cat > "$cluster/slurm.conf" <<EOF
ClusterName=mmtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/none
CredType=cred/none
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=600
NodeName=$node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=mmtest Nodes=$node Default=YES MaxTime=30 State=UP
EOF
export SLURM_CONF="$cluster/slurm.conf"

ctld_pid="" slurmd_pid=""
cleanup() {
  local status=$?
  if [ -n "$ctld_pid" ]; then
    scancel --quiet --full --partition mmtest 2> /dev/null || true
    for _ in $(seq 1 20); do
      [ -z "$(squeue -h -t PD,R,CG 2> /dev/null)" ] && break
      sleep 1
    done
  fi
  [ -z "$slurmd_pid" ] || kill "$slurmd_pid" 2> /dev/null || true
  [ -z "$ctld_pid" ] || kill "$ctld_pid" 2> /dev/null || true
  for pid in $slurmd_pid $ctld_pid; do
    for _ in $(seq 1 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.5; done
    kill -9 "$pid" 2> /dev/null || true
  done
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    echo "--- slurmctld log (tail)"; tail -n 30 "$cluster/log/slurmctld.log" 2> /dev/null || true
    echo "--- slurmd log (tail)"; tail -n 30 "$cluster/log/slurmd.log" 2> /dev/null || true
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

slurmctld -D -i -f "$SLURM_CONF" > "$cluster/log/slurmctld.out" 2>&1 &
ctld_pid=$!
for _ in $(seq 1 30); do scontrol ping 2> /dev/null | grep -q UP && break; sleep 0.5; done
scontrol ping | grep -q UP || fail "slurmctld did not come up ($cluster/log/slurmctld.out)"
slurmd -D -N "$node" -f "$SLURM_CONF" > "$cluster/log/slurmd.out" 2>&1 &
slurmd_pid=$!
for _ in $(seq 1 60); do [ "$(sinfo -h -n "$node" -o %T 2> /dev/null)" = idle ] && break; sleep 0.5; done
[ "$(sinfo -h -n "$node" -o %T)" = idle ] || fail "node $node is not idle: $(sinfo -h -n "$node" -o %T)"
echo "cluster up in $(($(date +%s) - started)) s: slurmctld :$ctld_port, slurmd :$slurmd_port, node $node ($(nproc) CPUs)"

# A small sequence, and the options every encode below shares.
"$bin/mmscene" --path walk --frames 40 --size 160x120 -o scene > /dev/null
opts=(--keyint 4)

# 1. The job array and the join, waited for.
"$script" --help | grep -q "job array" || fail "--help"
"$script" scene/transforms.json -o slurm.mmv --bin "$bin" --segments 3 --partition mmtest --time 10 --wait \
  -- "${opts[@]}" | tee submit1.log
[ -f slurm.mmv ] || fail "no joined stream"
grep -q "3 segments of" submit1.log || fail "expected 3 segments: $(cat submit1.log)"
grep -q "3 to encode, 0 already done" submit1.log || fail "the first submission must encode all 3"
grep -q "all 40 frames verified" submit1.log || fail "the join did not verify 40 frames"
echo "--- task logs"; cat slurm.mmv.parts/logs/task_*.log

# 2. The same segments run locally, without Slurm: mmenc --frames + mmcat, and mmenc --jobs 2.
segs=()
while read -r i first last _; do
  "$bin/mmenc" scene/transforms.json --frames "$first:$last" -o "local_$i.mmv" -q "${opts[@]}"
  segs+=("local_$i.mmv")
done < slurm.mmv.parts/plan.txt
[ ${#segs[@]} -eq 3 ] || fail "plan.txt lists ${#segs[@]} segments"
"$bin/mmcat" -q "${segs[@]}" -o local.mmv
cmp slurm.mmv local.mmv || fail "the Slurm stream differs from the local segments + mmcat"
"$bin/mmenc" scene/transforms.json -o jobs.mmv --jobs 2 --segments 3 -q "${opts[@]}"
cmp slurm.mmv jobs.mmv || fail "the Slurm stream differs from mmenc --jobs 2 --segments 3"
"$bin/mmdec" slurm.mmv --md5 -q > slurm.md5
"$bin/mmdec" local.mmv --verify slurm.md5 -q || fail "local.mmv does not verify"
echo "byte-identical: slurm.mmv = local segments + mmcat = mmenc --jobs 2 ($(stat -c %s slurm.mmv) bytes)"

# 3. Re-submission: nothing to do while everything is done and verified.
"$script" scene/transforms.json -o slurm.mmv --bin "$bin" --segments 3 --partition mmtest --wait \
  -- "${opts[@]}" | tee submit2.log
grep -q "nothing to do" submit2.log || fail "a complete re-submission must do nothing"

# 4. One segment damaged, the output gone, and an mmenc that fails once:
# only that segment is encoded again, after one retry, and the join redone.
printf 'x' >> slurm.mmv.parts/seg_0001.mmv
rm -f slurm.mmv
mkdir -p flaky
cat > flaky/mmenc <<EOF
#!/usr/bin/env bash
# Fails the first time it is asked to encode, then runs the real mmenc.
if [ ! -e "$work/flaky/failed_once" ] && [[ " \$* " == *" --frames "* ]]; then
  touch "$work/flaky/failed_once"; echo "flaky mmenc: failing on purpose" >&2; exit 3
fi
exec "$bin/mmenc" "\$@"
EOF
chmod +x flaky/mmenc
ln -s "$bin/mmdec" flaky/mmdec && ln -s "$bin/mmcat" flaky/mmcat
"$script" scene/transforms.json -o slurm.mmv --bin flaky --segments 3 --partition mmtest --retries 1 --wait \
  -- "${opts[@]}" | tee submit3.log
grep -q "1 to encode, 2 already done" submit3.log || fail "the re-submission must encode only segment 1"
[ -e flaky/failed_once ] || fail "the flaky mmenc never ran"
grep -q "failed (attempt 1), retrying" slurm.mmv.parts/logs/task_*_1.log || fail "no retry in the task log"
echo "--- the retried task's log"; cat "$(ls -t slurm.mmv.parts/logs/task_*_1.log | head -1)"
cmp slurm.mmv local.mmv || fail "the re-joined stream differs"

# 5. A task that keeps failing: the join is never run, the error is reported.
rm -f slurm.mmv slurm.mmv.parts/seg_0002.ok
rm -f flaky/mmenc
cat > flaky/mmenc <<EOF
#!/usr/bin/env bash
# Plans the segments (--print-segments) but never encodes one.
[[ " \$* " == *" --frames "* ]] && { echo "broken mmenc" >&2; exit 3; }
exec "$bin/mmenc" "\$@"
EOF
chmod +x flaky/mmenc
if "$script" scene/transforms.json -o slurm.mmv --bin flaky --segments 3 --partition mmtest --retries 0 --wait \
  -- "${opts[@]}" > submit4.log 2>&1; then
  fail "a submission whose task fails must fail: $(cat submit4.log)"
fi
grep -q "did not succeed" submit4.log || fail "the failure is not reported: $(cat submit4.log)"
grep -q "failed on all 1 attempts; giving up" slurm.mmv.parts/logs/task_*_2.log || fail "the failing task's log says nothing"
[ ! -e slurm.mmv ] || fail "a failed join left an output"
echo "--- the failing submission"; cat submit4.log; cat "$(ls -t slurm.mmv.parts/logs/task_*_2.log | head -1)"

# Errors name the file and the problem.
if "$script" missing.json -o x.mmv --bin "$bin" > err.log 2>&1; then fail "a missing input must fail"; fi
grep -q "missing.json: no such file" err.log || fail "error message: $(cat err.log)"
if "$script" scene/transforms.json -o x.mmv --bin "$bin" -- --frames 0:3 > err.log 2>&1; then
  fail "--frames among the mmenc options must fail"
fi
grep -q "'--frames' is set by" err.log || fail "error message: $(cat err.log)"

echo "slurm test passed in $(($(date +%s) - started)) s"
