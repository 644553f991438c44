#!/usr/bin/env bash
# Scene mode: `polydem run SCENE.toml --out DIR` on the examples (their physics checked
# by check_scene.py from the tables they write), a scene's run.toml runs again to the
# same bytes, thread counts and a kill/resume change no byte, grains taken from a
# pullout run, a scene with body records analysed and drawn as a pullout (at the end of
# the run and by `polydem analyze`), stages and bodies referred to by name, and bad scene
# files refused with status 2 and nothing written.
# Usage: test_scene.sh PATH/TO/polydem PATH/TO/examples
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
EXAMPLES=$(cd "$2" && pwd)
CHECK="$(dirname "${BASH_SOURCE[0]}")/check_scene.py"
CHECK=$(cd "$(dirname "$CHECK")" && pwd)/$(basename "$CHECK")
TABLES=(trajectories.csv contacts.csv energy.csv driven.csv bodies.csv)

# run_example NAME FILE: runs examples/FILE into runs/NAME and checks its physics.
run_example() {
  local name=$1 file=$2
  note "example $file"
  polydem run "$EXAMPLES/$file" --threads 1 --out "runs/$name"
  expect_status 0 "$file runs"
  local table
  for table in run.toml summary.json run.log "${TABLES[@]}" snapshots/grains.pvd snapshots/contacts.pvd; do
    check "$file: $table written" test -s "runs/$name/$table"
  done
  check "$file: summary.json says finished" grep -qE '"finished": *true' "runs/$name/summary.json"
  check "$file: a checkpoint" test -n "$(compgen -G "runs/$name/checkpoints/checkpoint-*.pdc")"
  if python3 "$CHECK" "$name" "runs/$name" >"runs/$name.check" 2>&1; then pass; else
    fail "$file: physics checks:"
    sed 's/^/    /' "runs/$name.check" >&2
  fi
  sed 's/^/   /' "runs/$name.check"
}

run_example impact two_grain_impact.toml
run_example incline square_on_incline.toml
run_example column settled_column.toml
run_example hexagon hexagon_pullout.toml
check "hexagon: the deposit settled before the clock started" grep -q "deposit: settled" runs/hexagon/run.log

# --- the run.toml of a scene is a scene file that gives the same run ---------------
note "run.toml of the column runs again, on 2 threads"
polydem run runs/column/run.toml --threads 2 --out runs/column-again
expect_status 0 "run of a scene's run.toml"
for table in "${TABLES[@]}"; do
  check "column again: $table byte-identical" cmp "runs/column/$table" "runs/column-again/$table"
done
check "column again: run.toml is a fixed point" cmp runs/column/run.toml runs/column-again/run.toml

# --- killed and resumed: the same bytes ------------------------------------------
# The column with a checkpoint every 2000 steps (60000 in all), from a copy of the
# example (its grains file goes with it).
mkdir -p jobs
sed 's/^checkpoint_period = .*/checkpoint_period = 0.02/' "$EXAMPLES/settled_column.toml" >jobs/column.toml
cp "$EXAMPLES/column_grains.csv" jobs/
polydem run jobs/column.toml --threads 1 --out runs/column-reference
expect_status 0 "column with frequent checkpoints"
for table in "${TABLES[@]}"; do
  check "frequent checkpoints change no result: $table" cmp "runs/column/$table" "runs/column-reference/$table"
done

note "column: SIGKILL in the run, resume"
start runs/kill run jobs/column.toml --threads 1 --out runs/kill
if stop_when runs/kill "$PID" 20000 0.013 KILL; then
  check "killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
  expect_prefix runs/kill/energy.csv runs/column/energy.csv "after the kill"
  polydem resume runs/kill --threads 2
  expect_status 0 "resume after SIGKILL"
  for table in "${TABLES[@]}"; do
    check "resumed after SIGKILL: $table byte-identical" cmp "runs/column/$table" "runs/kill/$table"
  done
  check "resumed: finished" grep -qE '"finished": *true' runs/kill/summary.json
else
  fail "the column ended (status $STOP_RC) before SIGKILL (checkpoint of step 20000)"
fi

note "hexagon: SIGTERM in the deposit, resume"
sed 's/^checkpoint_period = .*/checkpoint_period = 0.02/' "$EXAMPLES/hexagon_pullout.toml" >jobs/hexagon.toml
start runs/term run jobs/hexagon.toml --threads 1 --out runs/term
if stop_when runs/term "$PID" 4000 0.005 TERM; then
  check "SIGTERM exits with status 143 (got $STOP_RC)" test "$STOP_RC" -eq 143
  check "run.log tells the stop" grep -q "stopped by signal 15 at step" runs/term/run.log
  polydem resume runs/term --threads 1
  expect_status 0 "resume after SIGTERM"
  for table in "${TABLES[@]}"; do
    check "resumed after SIGTERM: $table byte-identical" cmp "runs/hexagon/$table" "runs/term/$table"
  done
else
  fail "the hexagon ended (status $STOP_RC) before SIGTERM (checkpoint of step 4000)"
fi
polydem resume runs/term
expect_status 0 "resume of a finished scene"
expect_stderr "finished already" "resume of a finished scene"

# --- the runner's behaviour, the same as the pullout's -------------------------------
note "hexagon: SIGHUP, then resume --set scene.dt (the time step a blow-up diagnosis names)"
start runs/hup run jobs/hexagon.toml --threads 1 --out runs/hup
if stop_when runs/hup "$PID" 4000 0.005 HUP; then
  check "SIGHUP exits with status 129 (got $STOP_RC)" test "$STOP_RC" -eq 129
  check "stderr names SIGHUP" grep -q "stopped by SIGHUP; checkpoint written" runs/hup.stderr
  expect_user_error "scene: resume --set of a key that shapes the state" \
    "resume --set scene.gravity=[0.0, -1.0]" "cannot change on resume" "scene.dt" \
    -- resume runs/hup --set 'scene.gravity=[0.0, -1.0]'
  expect_user_error "scene: resume --set of an unknown key" "scene.dtt" -- resume runs/hup --set scene.dtt=1e-6
  polydem resume runs/hup --threads 1 --set scene.dt=5e-6
  expect_status 0 "resume --set scene.dt=5e-6"
  check "resume --set: run.toml has the new time step" grep -qE '^dt = 5e-06 ' runs/hup/run.toml
  check "resume --set: run.log tells the change" grep -q "time step changed from 1e-05 s to 5e-06 s" runs/hup/run.log
  check "resume --set: finished" grep -qE '"finished": *true' runs/hup/summary.json
else
  fail "the hexagon ended (status $STOP_RC) before SIGHUP (checkpoint of step 4000)"
fi

note "column: a damaged newest checkpoint is refused, naming the intact older one"
rm -rf runs/damaged && cp -r runs/column runs/damaged
mapfile -t checkpoints < <(ls runs/damaged/checkpoints/checkpoint-*.pdc)
if [[ ${#checkpoints[@]} -ge 2 ]]; then
  newest=${checkpoints[-1]}
  truncate -s 1000 "$newest"
  expect_user_error "scene: truncated newest checkpoint" \
    "$newest: cannot continue from this checkpoint: truncated" "The older checkpoint ${checkpoints[-2]} (step " \
    -- resume runs/damaged
else
  fail "the column kept fewer than two checkpoints"
fi

# --- grains taken from a pullout run --------------------------------------------
note "grains from a pullout run's newest checkpoint and newest snapshot"
polydem run "${SHORT[@]}" --threads 1 --out runs/pullout
expect_status 0 "a short pullout"
cat >jobs/from_run.toml <<'EOF'
[scene]
duration = 0.002
dt = 5e-6

[[contact]]
youngs_modulus = 1e8

[[grains_from_run]]
run = "../runs/pullout"
window = [[0.0, 0.0], [0.12, 0.05]]

[[grains_from_run]]
run = "../runs/pullout"
state = "snapshot"
window = [[0.0, 0.05], [0.12, 1.0]]
offset = [0.5, 0.0]
keep_velocities = false

[[wall]]
segment = [[-1.0, 0.0], [2.0, 0.0]]
EOF
polydem run jobs/from_run.toml --threads 1 --out runs/from-run
expect_status 0 "a scene of grains from a pullout run"
from_checkpoint=$(grep -c '^[0-9]*,grain,default,.*,\.\./runs/pullout tag' runs/from-run/bodies.csv)
check "grains from the checkpoint and the snapshot (bodies.csv: $(grep -c ',grain,' runs/from-run/bodies.csv))" \
  test "$(grep -c ',grain,' runs/from-run/bodies.csv)" -gt 10
check "every grain names the run it came from" test "$from_checkpoint" -eq "$(grep -c ',grain,' runs/from-run/bodies.csv)"
check "one wall" test "$(grep -c ',wall,' runs/from-run/bodies.csv)" -eq 1

# --- body records: the pullout's analysis and figures; stages and bodies by name ------
note "a bar pulled out of a bed, its stages and body referred to by name: figures, summary, analyze"
cat >jobs/bar.toml <<'EOF'
[scene]
duration = 0.03
dt = 1e-5

[[contact]]
youngs_modulus = 1e7

[[wall]]
rectangle = [[-0.01, -0.01], [0.0, 0.3]]
[[wall]]
rectangle = [[0.0, -0.01], [0.08, 0.0]]
[[wall]]
rectangle = [[0.08, -0.01], [0.09, 0.3]]

[[driven]]
name = "bar"
rectangle = [[0.03, 0.0], [0.05, 0.005]]

[[stage]]
name = "bed"
kind = "deposit"
grains = 40
mean_radius = 0.003
left = 0.0
right = 0.08
on_top_of = "bar"
max_settle_time = 0.1

[[stage]]
name = "pull"
kind = "drive"
duration = 0.03

[[stage.motion]]
body = "bar"
velocity = [0.0, 0.05]

[[record]]
kind = "body"
stage = "pull"
body = "bar"
interval = 0.001
EOF
polydem run jobs/bar.toml --threads 1 --out runs/bar
expect_status 0 "a scene with a body record"
for figure in force_displacement alpha d_force coordination mu_eff downflow direction_evolution box_locations; do
  check "bar: figures/$figure.png" test -s "runs/bar/figures/$figure.png"
done
for key in '"records": [0-9]+' '"peak_force_N": [0-9]' '"force_curve"' '"dh_1_to_2_m"' '"slope_N_per_m"'; do
  check "bar: summary.json has $key" grep -qE "$key" runs/bar/summary.json
done
check "bar: run.toml keeps the names" grep -q '^name = "pull"' runs/bar/run.toml
check "bar: run.toml refers to the body by name" grep -q '^body = "bar" ' runs/bar/run.toml
check "bar: run.toml refers to the stage by name" grep -q '^stage = "pull" ' runs/bar/run.toml
rm runs/bar/figures/force_displacement.png
polydem analyze runs/bar
expect_status 0 "analyze of a scene's run"
check "analyze of a scene: the force curve on stdout" grep -q '"linear_fit"' "$WORK/last.out"
check "analyze of a scene: figures drawn again" test -s runs/bar/figures/force_displacement.png
check "analyze of a scene: snapshots re-analysed" test -s runs/bar/reanalysis/alpha.csv
check "analyze of a scene: summary.json still a scene's" grep -q '"kind": "scene"' runs/bar/summary.json
polydem analyze runs/bar --set analysis.smoothing_window_fraction=0.2
expect_status 0 "analyze --set of a scene's run"
check "analyze --set: in run.toml" grep -qE '^smoothing_window_fraction = 0.2 ' runs/bar/run.toml
expect_user_error "analyze --set of a scene's key" "only analysis.* keys" \
  -- analyze runs/bar --set scene.dt=1e-6
expect_user_error "analyze of a scene without body records" \
  "runs/impact is a scene's run without body records" '[[record]] of kind "body"' \
  -- analyze runs/impact

# --- bad scene files --------------------------------------------------------------
# Line numbers are asserted, so keep these layouts.
cat >jobs/unknown_key.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6

[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
velocty = [1.0, 0.0]
EOF
cat >jobs/wrong_type.toml <<'EOF'
[scene]
duration = 0.01
dt = "small"
EOF
cat >jobs/out_of_range.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[contact]]
mu = -0.5
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
EOF
cat >jobs/unknown_material.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[material]]
name = "sand"
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
material = "snad"
EOF
cat >jobs/not_convex.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[wall]]
vertices = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.2], [2.0, 1.0], [0.0, 1.0]]
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 2.0]
EOF
cat >jobs/big_dt.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-3
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
EOF
cat >jobs/no_grains.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[wall]]
rectangle = [[0.0, 0.0], [1.0, 1.0]]
EOF
cat >jobs/bad_table.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.1]
[[driven]]
rectangle = [[0.0, 0.0], [1.0, 0.01]]
velocity = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
EOF
cat >jobs/single_grain_table.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[grain]
corners = 6
EOF
cat >jobs/unknown_name.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.1]
[[driven]]
name = "bar"
rectangle = [[0.0, 0.0], [1.0, 0.01]]
[[stage]]
name = "pull"
kind = "drive"
duration = 0.01
[[stage.motion]]
body = "baz"
EOF
cat >jobs/duplicate_name.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.1]
[[driven]]
name = "bar"
rectangle = [[0.0, 0.0], [1.0, 0.01]]
[[driven]]
name = "bar"
rectangle = [[0.0, 0.5], [1.0, 0.51]]
EOF
cat >jobs/missing_csv.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[grains_csv]]
file = "nowhere.csv"
EOF
printf 'tag,x,y\n1,0,0\n1,0.01,0\n1,0.01,zero\n' >jobs/bad_row.csv
cat >jobs/bad_csv.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[[grains_csv]]
file = "bad_row.csv"
EOF

expect_user_error "scene: unknown key" \
  "jobs/unknown_key.toml:9:" "unknown key 'grain[0].velocty'" "did you mean 'grain[0].velocity'" \
  -- run jobs/unknown_key.toml --out runs/bad
expect_user_error "scene: wrong type" \
  "jobs/wrong_type.toml:3:" "'scene.dt' must be a number" \
  -- run jobs/wrong_type.toml --out runs/bad
expect_user_error "scene: out of range" \
  "jobs/out_of_range.toml:5:" "'contact[0].mu' = -0.5 is out of range" \
  -- run jobs/out_of_range.toml --out runs/bad
expect_user_error "scene: unknown material" \
  "jobs/unknown_material.toml:10:" "'grain[0].material' = \"snad\" is not a [[material]]" "did you mean 'sand'" \
  -- run jobs/unknown_material.toml --out runs/bad
expect_user_error "scene: a polygon that is not convex" \
  "jobs/not_convex.toml:5:" "'wall[0].vertices' is not a strictly convex polygon" \
  -- run jobs/not_convex.toml --out runs/bad
expect_user_error "scene: time step above the stable bound" \
  "'scene.dt'" "stable bound" "grain[0]" \
  -- run jobs/big_dt.toml --out runs/bad
expect_user_error "scene: nothing to simulate" \
  "no grain to simulate" \
  -- run jobs/no_grains.toml --out runs/bad
expect_user_error "scene: times of a table that do not increase" \
  "jobs/bad_table.toml:10:" "'driven[0].velocity': the times must increase" \
  -- run jobs/bad_table.toml --out runs/bad
expect_user_error "scene: [grain] instead of [[grain]]" \
  "jobs/single_grain_table.toml:4:" "write [[grain]]" \
  -- run jobs/single_grain_table.toml --out runs/bad
expect_user_error "scene: a name that no driven body has" \
  "jobs/unknown_name.toml:16:8: key 'stage[0].motion[0].body' = \"baz\" is not the name of a driven body" \
  "the names here are \"bar\"; did you mean 'bar'?" \
  -- run jobs/unknown_name.toml --out runs/bad
expect_user_error "scene: two driven bodies of one name" \
  "jobs/duplicate_name.toml:12:8: key 'driven[1].name' = \"bar\" names a second driven body" \
  "'driven[0].name' at jobs/duplicate_name.toml:9:8 has that name already" \
  -- run jobs/duplicate_name.toml --out runs/bad
expect_user_error "scene: missing grains CSV" \
  "nowhere.csv" "cannot open" \
  -- run jobs/missing_csv.toml --out runs/bad
expect_user_error "scene: bad row in a grains CSV" \
  "bad_row.csv:4:" "finite numbers" \
  -- run jobs/bad_csv.toml --out runs/bad
# --set on a scene: the scene's own key names, the pullout's messages.
expect_user_error "scene: --set of an unknown key" \
  "--set: unknown key 'scene.dtt'" "did you mean 'scene.dt'" \
  -- run jobs/big_dt.toml --set scene.dtt=1e-6 --out runs/bad
expect_user_error "scene: --set of the pullout's time step" \
  "--set: unknown key 'time.dt'; did you mean 'scene.dt'?" \
  -- run jobs/big_dt.toml --set time.dt=1e-6 --out runs/bad
expect_user_error "scene: --set of a pullout key" \
  "--set: unknown key 'box.width'" "'scene.dt'" "'grain[0]." \
  -- run jobs/big_dt.toml --set box.width=1.0 --out runs/bad
expect_user_error "scene: --set of an element's key out of range" \
  "--set contact[0].mu: key 'contact[0].mu' = -0.1 is out of range: it must be >= 0.0" \
  -- run jobs/out_of_range.toml --set 'contact[0].mu=-0.1' --out runs/bad
expect_user_error "scene: --set with a bare word for a number" \
  "--set scene.dt: key 'scene.dt' must be a number" \
  -- run jobs/big_dt.toml --set scene.dt=small --out runs/bad
expect_user_error "scene: --set of a time step above the stable bound" \
  "'scene.dt'" "stable bound" \
  -- run jobs/unknown_material.toml --set 'grain[0].material="sand"' --set scene.dt=1e-3 --out runs/bad
expect_user_error "scene: --set of a step-count interval" \
  "key 'output.energy_interval' counted steps" "'output.energy_period' (s)" \
  -- run jobs/big_dt.toml --set output.energy_interval=100 --out runs/bad
expect_user_error "scene: --preset does not apply" \
  "scene file" "--preset" \
  -- run jobs/big_dt.toml --preset tiny --out runs/bad
note "scene: --set changes a scene and is recorded in its run.toml"
polydem run jobs/big_dt.toml --set scene.dt=1e-6 --set scene.duration=2e-4 --set 'grain[0].velocity=[0.5, 0.0]' \
  --threads 1 --out runs/set
expect_status 0 "a scene run with --set"
check "--set: run.toml has the time step" grep -qE '^dt = 1e-06 ' runs/set/run.toml
check "--set: run.toml has the duration" grep -qE '^duration = 2e-04 ' runs/set/run.toml
check "--set: run.toml has the velocity" grep -qE '^velocity = \[0.5, 0.0\]' runs/set/run.toml
check "--set: run.log names the overrides" grep -q -- "--set scene.dt=1e-6" runs/set/run.log
check "--set: 200 steps" grep -qE '"scene_steps": *200' runs/set/summary.json
polydem run runs/set/run.toml --threads 1 --out runs/set-again
expect_status 0 "the run.toml of a scene run with --set"
check "--set: run.toml is a fixed point" cmp runs/set/run.toml runs/set-again/run.toml

# Output intervals are seconds; step counts (output.*_interval) are refused naming the key to use.
cat >jobs/step_intervals.toml <<'EOF'
[scene]
duration = 0.01
dt = 1e-6
[output]
energy_interval = 100
[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
EOF
expect_user_error "scene: a step-count interval" \
  "jobs/step_intervals.toml:5:19: key 'output.energy_interval' counted steps" \
  "write 'output.energy_period' (s) instead" "energy_period = 1e-04)" \
  -- run jobs/step_intervals.toml --out runs/bad
before=$(tree_digest runs/impact)
expect_user_error "scene: existing run directory without --force" \
  "runs/impact" "--force" \
  -- run "$EXAMPLES/two_grain_impact.toml" --out runs/impact
check "existing scene run directory unchanged" test "$before" == "$(tree_digest runs/impact)"

finish
