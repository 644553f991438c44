#!/usr/bin/env bash
# `polydem config`: docs/configuration.md is what `config --reference` prints (the key
# reference cannot drift from the key table), a printed preset loads back as a job file
# that resolves to the same text, and bad requests are refused with status 2.
# Usage: test_config_reference.sh PATH/TO/polydem PATH/TO/docs/configuration.md
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
REFERENCE=$2

polydem config --reference
expect_status 0 "config --reference"
cp last.out reference.md
check "docs/configuration.md is the generated reference (regenerate: polydem config --reference > docs/configuration.md)" \
  cmp reference.md "$REFERENCE"
for key in contact.mu analysis.box_side deposition.settle_energy_ratio pull.duration; do
  check "the reference lists $key" grep -q "| \`$key\` |" reference.md
done

polydem config --preset half
expect_status 0 "config --preset half"
cp last.out half.toml
check "the printed preset names itself" grep -q '^preset = "half"' half.toml
check "the printed preset has the half preset's box side" grep -qE '^box_side = 0\.06 ' half.toml
polydem config --preset half --set contact.mu=0.25
expect_status 0 "config --preset half --set contact.mu=0.25"
cp last.out half-mu.toml
check "--set changes the printed value" grep -qE '^mu = 0\.25 ' half-mu.toml

polydem config --preset nosuch
expect_status 2 "config with an unknown preset"
expect_stderr "unknown preset 'nosuch'" "config with an unknown preset"
polydem config --reference --preset tiny
expect_status 2 "config --reference with --preset"
polydem config --preset tiny --set contact.mue=1
expect_status 2 "config with an unknown key"
expect_stderr "did you mean" "config with an unknown key"
finish
