#!/usr/bin/env bash
# Bad input to `polydem run` / `polydem resume`: exit status 2, a message naming the
# key or file (and for a file its line), and nothing created or overwritten.
# Usage: test_bad_input.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# Configuration files. Line numbers are asserted, so keep these layouts.
mkdir -p jobs
cat >jobs/unknown_key.toml <<'EOF'
# a pullout job
[run]
preset = "tiny"

[contact]
mue = 0.3
EOF
cat >jobs/wrong_type.toml <<'EOF'
[run]
preset = "tiny"
[contact]
mu = "high"
EOF
cat >jobs/wrong_int.toml <<'EOF'
[run]
preset = "tiny"
[grains]
min_corners = 6.5
EOF
cat >jobs/broken.toml <<'EOF'
[run]
preset = "tiny"
[contact
mu = 0.3
EOF
cat >jobs/negative_mu.toml <<'EOF'
[run]
preset = "tiny"
[contact]
mu = -0.2
EOF
cat >jobs/unknown_preset.toml <<'EOF'
[run]
preset = "gigantic"
EOF
cat >jobs/big_dt.toml <<'EOF'
[run]
preset = "tiny"
[time]
dt = 1e-3
EOF
cat >jobs/top_level_mu.toml <<'EOF'
mu = 0.3
EOF

expect_user_error "unknown key in a file" \
  "jobs/unknown_key.toml:6:" "unknown key 'contact.mue'" "did you mean 'contact.mu'" \
  -- run jobs/unknown_key.toml --out runs/a
expect_user_error "key in the wrong table" \
  "jobs/top_level_mu.toml:1:" "unknown key 'mu'" "did you mean 'contact.mu'" \
  -- run jobs/top_level_mu.toml --out runs/a
expect_user_error "wrong type (string for a number)" \
  "jobs/wrong_type.toml:4:" "'contact.mu' must be a number" \
  -- run jobs/wrong_type.toml --out runs/a
expect_user_error "wrong type (float for an integer)" \
  "jobs/wrong_int.toml:4:" "'grains.min_corners' must be an integer" \
  -- run jobs/wrong_int.toml --out runs/a
expect_user_error "broken TOML" \
  "jobs/broken.toml:3:" "not valid TOML" \
  -- run jobs/broken.toml --out runs/a
expect_user_error "mu < 0 in a file" \
  "'contact.mu'" "out of range" \
  -- run jobs/negative_mu.toml --out runs/a
expect_user_error "mu < 0 with --set" \
  "'contact.mu'" "out of range" \
  -- run "${SHORT[@]}" --set contact.mu=-0.1 --out runs/a
expect_user_error "unknown preset with --preset" \
  "unknown preset 'gigantic'" \
  -- run --preset gigantic --out runs/a
expect_user_error "unknown preset named in a file" \
  "jobs/unknown_preset.toml" "unknown preset 'gigantic'" \
  -- run jobs/unknown_preset.toml --out runs/a
expect_user_error "missing configuration file" \
  "jobs/no_such_job.toml" \
  -- run jobs/no_such_job.toml --out runs/a
expect_user_error "a folder as configuration file" \
  "jobs" \
  -- run jobs --out runs/a
expect_user_error "time step above the stable bound in a file" \
  "'time.dt'" "stable bound" \
  -- run jobs/big_dt.toml --out runs/a
expect_user_error "time step above the stable bound with --set" \
  "'time.dt'" "stable bound" \
  -- run "${SHORT[@]}" --set time.dt=1e-3 --out runs/a
expect_user_error "--set without '='" \
  "contact.mu" "key=value" \
  -- run "${SHORT[@]}" --set contact.mu --out runs/a
expect_user_error "--set of an unknown key" \
  "unknown key 'contact.mue'" "did you mean 'contact.mu'" \
  -- run "${SHORT[@]}" --set contact.mue=0.3 --out runs/a
expect_user_error "--set with a bare word for a number" \
  "'contact.mu' must be a number" \
  -- run "${SHORT[@]}" --set contact.mu=high --out runs/a
expect_user_error "plate wider than the box" \
  "'plate.width'" \
  -- run "${SHORT[@]}" --set plate.width=0.5 --out runs/a
expect_user_error "more grains than fit" \
  "more grains than fit" "'box.height'" \
  -- run "${SHORT[@]}" --set deposition.grains_above=100000 --out runs/a
expect_user_error "both --preset and a file" \
  "not both" \
  -- run jobs/negative_mu.toml --preset tiny --out runs/a
# Without --out the run would go to out/<preset>: nothing may appear there either.
expect_user_error "bad input without --out" \
  "'contact.mu'" \
  -- run "${SHORT[@]}" --set contact.mu=-1
expect_user_error "resume of a missing folder" \
  "runs/nowhere" \
  -- resume runs/nowhere
mkdir -p runs/empty
expect_user_error "resume of a folder that is not a run directory" \
  "runs/empty" "run.toml" \
  -- resume runs/empty
# Bare commands print their usage and exit 2, starting nothing (a bare `polydem run`
# used to start a full default run into out/default).
expect_user_error "bare polydem: usage" "Usage:" "run" "resume" "give a command" --
expect_user_error "bare run: usage, nothing started" "Usage:" "--preset" "run needs what to run" -- run
check "bare run created no out/" test ! -e out
expect_user_error "bare resume: usage" "Usage:" "resume needs the run directory" -- resume
expect_user_error "unknown command: the commands named" "unknown command 'frobnicate'" \
  "run, resume" -- frobnicate
polydem run --preset tiny --no-such-option
expect_status 2 "unknown option"
# Ranges in the option's own terms, not CLI11's largest double.
expect_user_error "negative --threads" "'-3' is not a whole number >= 0" -- \
  run "${SHORT[@]}" --threads -3 --out runs/a
check "the --threads message is one short line" test "$(wc -c <last.err)" -lt 200
expect_user_error "bench --steps 0" "'0' is not a whole number >= 1" -- bench --steps 0
check "negative --threads created nothing" test ! -e runs/a

# An existing run directory: refused without --force, its files unchanged; refused
# with --force too when the configuration is bad; overwritten with --force.
note "a short run into runs/existing"
polydem run "${SHORT[@]}" --threads 1 --out runs/existing
expect_status 0 "first run into runs/existing"
echo "notes of the user" >runs/existing/notes.txt
before=$(tree_digest runs/existing)

expect_user_error "existing run directory without --force" \
  "runs/existing" "--force" \
  -- run "${SHORT[@]}" --threads 1 --out runs/existing
check "existing run directory unchanged after the refusal" test "$before" == "$(tree_digest runs/existing)"

expect_user_error "existing run directory with --force but a bad configuration" \
  "'contact.mu'" \
  -- run "${SHORT[@]}" --set contact.mu=-1 --threads 1 --force --out runs/existing
check "existing run directory unchanged after a bad --force run" test "$before" == "$(tree_digest runs/existing)"

mkdir -p runs/foreign && echo "precious" >runs/foreign/data.txt
expect_user_error "a non-empty folder that is no run directory" \
  "runs/foreign" \
  -- run "${SHORT[@]}" --out runs/foreign

# --force with a different job: the results are replaced by the new job's.
old_csv=$(sha256sum <runs/existing/pullout.csv)
polydem run "${SHORT[@]}" --set contact.mu=0.25 --threads 1 --force --out runs/existing
expect_status 0 "run with --force into an existing run directory"
check "--force: run.toml is the new job's" grep -qE '^mu = 0\.25( |$)' runs/existing/run.toml
check "--force: pullout.csv was rewritten" test "$old_csv" != "$(sha256sum <runs/existing/pullout.csv)"
check "--force: pullout.csv starts with the header" test "$(head -1 runs/existing/pullout.csv)" == "$PULLOUT_HEADER"
check "--force: the user's own file is kept" grep -q "notes of the user" runs/existing/notes.txt
checkpoints=(runs/existing/checkpoints/checkpoint-*.pdc)
check "--force: at most two checkpoints, of the new job" test ${#checkpoints[@]} -le 2 -a -e "${checkpoints[0]}"
check "--force: log holds the new run only" test "$(grep -c 'polydem run:' runs/existing/run.log)" -eq 1

finish
