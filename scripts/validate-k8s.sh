#!/usr/bin/env bash
# Validates the Kubernetes manifests of examples/cluster/ offline:
#  1. against the Kubernetes API schemas (PyPI `kubernetes-validate`, which ships them;
#     --strict rejects unknown fields), for the oldest version with every field used
#     (backoffLimitPerIndex: 1.29) and the newest the validator knows;
#  2. against the example itself: an Indexed Job whose ARNS_SHARD_COUNT equals its
#     completions, which runs `arns sweep … --shard auto` with the plan of sweep.sbatch into
#     the directory the merge Job merges from.
# The validator goes into a venv in $ARNS_K8S_VENV (default /var/tmp/arns-k8s-venv), once.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${ARNS_K8S_VENV:-/var/tmp/arns-k8s-venv}
if ! "$venv/bin/kubernetes-validate" --version >/dev/null 2>&1; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "kubernetes-validate==1.37.0"
fi
manifests=(examples/cluster/sweep-job.yaml examples/cluster/merge-job.yaml)
for k in 1.29.0 1.37.0; do
  "$venv/bin/kubernetes-validate" --strict --quiet -k "$k" "${manifests[@]}"
done
plan_file=$(mktemp)
trap 'rm -f "$plan_file"' EXIT
bash scripts/cluster-plan.sh > "$plan_file"
"$venv/bin/python" - "${manifests[@]}" "$plan_file" <<'PY'
import sys, yaml
sweep_file, merge_file, plan_file = sys.argv[1:]
plan = open(plan_file).read().splitlines()
docs = {d["kind"]: d for d in yaml.safe_load_all(open(sweep_file))}
job = docs["Job"]["spec"]
fail = []
def check(cond, what):
    if not cond:
        fail.append(what)
check(job.get("completionMode") == "Indexed", "the sweep Job is not completionMode: Indexed")
(c,) = job["template"]["spec"]["containers"]
cmd = c["command"]
env = {e["name"]: e.get("value") for e in c.get("env", [])}
check(env.get("ARNS_SHARD_COUNT") == str(job["completions"]),
      f"ARNS_SHARD_COUNT {env.get('ARNS_SHARD_COUNT')!r} != completions {job['completions']}")
check(cmd[:2] == ["arns", "sweep"], f"command {cmd[:2]} is not arns sweep")
check(cmd[2:2 + len(plan)] == plan, f"plan {cmd[2:2 + len(plan)]} != sweep.sbatch's {plan}")
opt = lambda name: cmd[cmd.index(name) + 1] if name in cmd else None
check(opt("--shard") == "auto", "the sweep does not run --shard auto")
claim = docs["PersistentVolumeClaim"]["metadata"]["name"]
(merge,) = [d for d in yaml.safe_load_all(open(merge_file))]
mc = merge["spec"]["template"]["spec"]["containers"][0]["command"]
check(mc[:2] == ["arns", "sweep-merge"], f"merge command {mc[:2]}")
check(mc[3:] == [opt("--out")], f"merge reads {mc[3:]}, the sweep writes {opt('--out')}")
for d in (docs["Job"], merge):
    vols = d["spec"]["template"]["spec"]["volumes"]
    check([v["persistentVolumeClaim"]["claimName"] for v in vols] == [claim],
          f"{d['metadata']['name']} does not mount the claim {claim}")
if fail:
    sys.exit("validate-k8s: " + "; ".join(fail))
print(f"validate-k8s: {sweep_file}, {merge_file}: schemas (1.29, 1.37) and the example's "
      f"invariants hold ({job['completions']} shards of {plan[0]})")
PY
