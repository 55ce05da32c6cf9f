#!/usr/bin/env bash
# Training survives a kill: a short IAHRL training run is killed with SIGKILL after its first
# checkpoint; the same command then resumes from it (networks, optimisers, temperature, replay,
# step count) and finishes. usage: resume_test.sh IAHRL SOURCE_DIR
set -u
iahrl=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/train.yaml" <<YAML
containers:
  - name: train
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, seed: 0, command_timeout_s: 60.0}}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - plugin: decision::AttentionSac
        name: decision
        params_file: $src/components/decision/params.yaml
        params: {policy: iahrl, mode: train, actions: 2, checkpoint: $work/p.ckpt, checkpoint_every: 5,
                 train_steps: 4000, sac: {warmup: 8, batch: 8, horizon_steps: 10}}
      - plugin: control::PidController
        name: controller
        params_file: $src/components/control/params.yaml
YAML
"$iahrl" launch "$work/train.yaml" > "$work/first.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
  grep -q "checkpoint $work/p.ckpt at" "$work/first.log" 2>/dev/null && break
  sleep 0.1
done
sleep 0.5
pkill -KILL -P "$pid" 2>/dev/null; kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
[[ -s "$work/p.ckpt" ]] || { echo "FAIL: no checkpoint before the kill"; tail -20 "$work/first.log"; exit 1; }
before=$(grep -o 'checkpoint [^ ]* at [0-9]* updates' "$work/first.log" | tail -1 | awk '{print $4}')
timeout 300 "$iahrl" launch "$work/train.yaml" > "$work/second.log" 2>&1
rc=$?
loaded=$(grep -o 'loaded [^ ]* ([0-9]* updates' "$work/second.log" | head -1 | grep -o '([0-9]*' | tr -d '(')
final=$(grep -o 'trained for [0-9]* steps ([0-9]* updates' "$work/second.log" | grep -o '([0-9]*' | tr -d '(')
echo "killed after checkpoint at ${before:-?} updates; resumed from ${loaded:-?}; finished at ${final:-?} (exit $rc)"
if [[ $rc -ne 0 || -z "$loaded" || -z "$final" || "$loaded" -lt 1 || "$final" -le "$loaded" ]]; then
  echo "FAIL"; tail -20 "$work/second.log"; exit 1
fi
echo "ok: training resumed after SIGKILL"
