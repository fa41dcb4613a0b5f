#!/usr/bin/env bash
# The hostile inputs of the reliability issue (issue 23), regenerated and run under a 4 GB address
# space: each must end within 10 s with a message and an exit code below 128 (no crash, no hang,
# no bad_alloc), or, where the input is legal, succeed. Prints one line per input; exit 1 if any fails.
#   scripts/hostile_inputs.sh   (after scripts/build.sh)
set -uo pipefail
cd "$(dirname "$0")/.."
apnav=$PWD/build/bin/apnav
[[ -x $apnav ]] || { echo "hostile_inputs.sh: build first (bash scripts/build.sh)" >&2; exit 2; }
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
failures=0
# run NAME EXPECT CMD...: EXPECT is "error" (exit 1-127 with "error" in the output) or "ok" (exit 0).
run() {
  local name=$1 expect=$2
  shift 2
  local t0 t1 code
  t0=$(date +%s.%N)
  (ulimit -v 4000000; exec timeout -s KILL 10 "$@") > "$d/out" 2>&1
  code=$?
  t1=$(date +%s.%N)
  local secs msg verdict=ok
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
  msg=$(grep -m1 -i "error" "$d/out" | cut -c1-150)
  if [[ $expect == error ]]; then
    { (( code >= 1 && code < 128 )) && [[ -n $msg ]]; } || verdict=FAILED
  else
    (( code == 0 )) || verdict=FAILED
    msg=$(tail -n 1 "$d/out" | cut -c1-150)
  fi
  [[ $verdict == ok ]] || failures=$((failures + 1))
  printf '%-7s %-44s exit %3d  %5s s  %s\n' "$verdict" "$name" "$code" "$secs" "$msg"
}
base=$PWD/configs/base.yaml
robot=$PWD/robots/apnav_quadrotor.urdf

# YAML: a billion laughs, a device, nesting, an extends chain of 20,000 files, an empty scenario.
{
  echo "l0: &l0 [x, x, x, x, x, x, x, x, x, x]"
  for i in 1 2 3 4 5 6 7 8 9; do
    printf 'l%d: &l%d [' "$i" "$i"
    for k in 0 1 2 3 4 5 6 7 8 9; do printf '%s*l%d' "$([[ $k == 0 ]] || echo ', ')" $((i - 1)); done
    echo "]"
  done
} > "$d/bomb.yaml"
run "YAML alias bomb" error "$apnav" config show "$d/bomb.yaml"
run "config show /dev/zero" error "$apnav" config show /dev/zero
printf 'extends: /dev/zero\nname: z\n' > "$d/zero.yaml"
run "extends: /dev/zero" error "$apnav" config show "$d/zero.yaml"
python3 -c "print('a: ' + '[' * 50000 + ']' * 50000)" > "$d/deep.yaml"
run "YAML nested 50,000 deep" error "$apnav" config show "$d/deep.yaml"
mkdir -p "$d/chain"
for i in $(seq 0 19999); do printf 'extends: c%d.yaml\n' $((i + 1)) > "$d/chain/c$i.yaml"; done
printf 'extends: %s\n' "$base" > "$d/chain/c20000.yaml"
run "extends chain of 20,000 files" error "$apnav" config show "$d/chain/c0.yaml"
: > "$d/empty.yaml"
run "empty scenario" error "$apnav" check "$d/empty.yaml"

# Numbers out of range: before any conversion.
run "episode_timeout_s .inf" error "$apnav" run "$base" --set env.episode_timeout_s=.inf --policy hover --steps 5
run "episode_timeout_s 2.2e8" error "$apnav" run "$base" --set env.episode_timeout_s=2.2e8 --policy hover --steps 5
run "eval --world-timeout 1e300" error "$apnav" eval --worlds station_hall --world-timeout 1e300 --out "$d/ev"

# URDF: non-finite numbers, 50,000 nested elements, 207,000 links.
sed '0,/<mass value="2.80"\/>/s//<mass value="nan"\/>/' "$robot" > "$d/nan_root.urdf"
run "URDF root mass nan" error "$apnav" check "$d/nan_root.urdf"
sed '0,/<mass value="0.01"\/>/s//<mass value="inf"\/>/' "$robot" > "$d/inf_link.urdf"
run "URDF link mass inf" error "$apnav" check "$d/inf_link.urdf"
sed '0,/ixx="1e-6"/s//ixx="nan"/' "$robot" > "$d/nan_inertia.urdf"
run "URDF inertia nan" error "$apnav" check "$d/nan_inertia.urdf"
python3 -c "print('<robot name=\"r\">' + '<link name=\"a\">' * 50000 + '</link>' * 50000 + '</robot>')" > "$d/nested.urdf"
run "URDF 50,000 nested elements" error "$apnav" check "$d/nested.urdf"
python3 - "$d/links.urdf" <<'PY'
import sys
n = 207000
with open(sys.argv[1], "w") as f:
    f.write('<robot name="r">\n<link name="l0"/>\n')
    for i in range(1, n):
        f.write(f'<link name="l{i}"/><joint name="j{i}" type="fixed"><parent link="l{i-1}"/><child link="l{i}"/></joint>\n')
    f.write("</robot>\n")
PY
run "URDF 207,000 links" error "$apnav" check "$d/links.urdf"

# Policy files: 64 bytes flipped inside a tensor; a truncated file.
policy=$PWD/models/policy_active_grid_nt_fast_paper_protocol.pt
python3 - "$policy" "$d/flipped.pt" <<'PY'
import sys
data = bytearray(open(sys.argv[1], "rb").read())
mid = len(data) // 2
for i in range(mid, mid + 64):
    data[i] ^= 0xFF
open(sys.argv[2], "wb").write(data)
PY
run "policy with 64 bytes flipped" error "$apnav" run configs/shipped/active_grid_nt_fast.yaml \
  --set "policy.model=$d/flipped.pt" --steps 2 --envs 1
head -c 100000 "$policy" > "$d/truncated.pt"
run "truncated policy" error "$apnav" run configs/shipped/active_grid_nt_fast.yaml \
  --set "policy.model=$d/truncated.pt" --steps 2 --envs 1

# Resources: more envs than memory, a full disk, an unwritable run directory.
run "--envs 65536" error "$apnav" run "$base" --policy hover --steps 1 --envs 65536
run "--trajectory /dev/full" error "$apnav" run "$base" --policy hover --steps 3 --envs 1 --trajectory /dev/full
run "train --out under /proc" error "$apnav" train "$base" --out /proc/apnav_run -t warm_start.iterations=0 --iterations 1 -q
run "bench_train --help" ok "$PWD/build/bin/bench_train" --help

if (( failures )); then
  echo "hostile_inputs.sh: $failures input(s) failed"
  exit 1
fi
echo "hostile_inputs.sh: every input ended with a message and a code below 128 within 10 s"
