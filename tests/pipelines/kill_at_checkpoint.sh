#!/usr/bin/env bash
# A RUN prefix that interrupts a tool as a crash would: it runs the command,
# waits for the first checkpoint of its output (OUT.ckpt.h5 beside -o OUT.h5)
# and kills the tool with SIGKILL. Exit 137 like a killed command; exit 3 if
# the tool finished before writing a checkpoint (give it --checkpoint-every).
#   RUN=tests/pipelines/kill_at_checkpoint.sh make TARGET ...
set -u
out=
args=("$@")
for ((k = 0; k < ${#args[@]}; ++k)); do
  [ "${args[k]}" = -o ] || [ "${args[k]}" = --out ] && out=${args[k + 1]}
done
[ -n "$out" ] || { echo "kill_at_checkpoint: no -o in: $*" >&2; exit 2; }
ckpt=${out%.h5}.ckpt.h5
rm -f "$ckpt"
"$@" &
pid=$!
while kill -0 "$pid" 2> /dev/null; do
  if [ -f "$ckpt" ]; then
    kill -KILL "$pid"
    wait "$pid" 2> /dev/null
    echo "kill_at_checkpoint: killed $1 after its first checkpoint $ckpt" >&2
    exit 137
  fi
  sleep 0.005
done
wait "$pid"
echo "kill_at_checkpoint: $1 finished (exit $?) before writing $ckpt" >&2
exit 3
