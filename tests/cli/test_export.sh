#!/usr/bin/env bash
# `polydem export DIR --hdf5`: the HDF5 file of a short run read back with h5py holds
# what the run directory holds (pullout.csv to its printed digits in its column order,
# counts as integers, boxes, the field tables, one group per snapshot state in time
# order with its grains and contacts, run.toml), an existing output is replaced whole,
# and a folder that is not a run is refused (2).
# Usage: test_export.sh PATH/TO/polydem
TESTS=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$TESTS/cli_common.sh"

# The Python that has h5py and VTK (scripts/setup.sh installs Debian's python3-h5py and
# python3-vtk9, which a python3 of its own earlier in PATH does not see).
PY=""
for candidate in python3 /usr/bin/python3; do
  if "$candidate" -c 'import h5py, vtk' 2>/dev/null; then
    PY=$candidate
    break
  fi
done
if [[ -z $PY ]]; then
  echo "test_export: no python3 with h5py and vtk (apt-get install python3-h5py python3-vtk9; scripts/setup.sh)" >&2
  exit 1
fi

D=runs/r
note "short tiny run with two field steps"
polydem run "${SHORT[@]}" --set 'analysis.field_steps_dh=[1e-9, 3.99e-4]' --threads 1 --out $D
expect_status 0 "short run"

note "export into the run directory"
polydem export $D --hdf5
expect_status 0 "export $D --hdf5"
check "the default output is DIR/run.h5" test -s $D/run.h5

# check_h5 FILE DIR: every check of the file against the run directory; prints what failed.
# check_hdf5.py has the tables and the snapshots' order; this the snapshots' contents
# against their ParaView files.
check_h5() {
  "$PY" "$TESTS/check_hdf5.py" "$1" "$2" || return
  "$PY" - "$1" "$2" <<'PYEOF'
import csv, glob, os, sys
import h5py
import vtk
from vtk.util.numpy_support import vtk_to_numpy

path, run = sys.argv[1], sys.argv[2]
failures = []
def expect(condition, what):
    if not condition:
        failures.append(what)

def read_vtp(path):
    """The snapshot file as VTK reads it (binary appended zlib or ASCII alike)."""
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()

with h5py.File(path, "r") as h5:
    # Root attributes.
    expect(str(h5.attrs["polydem_version"]).startswith("polydem "), "polydem_version attribute")
    expect(h5.attrs["run_toml"] == open(os.path.join(run, "run.toml")).read(), "run_toml is run.toml's text")

    # One group per snapshot state, grains and contacts as in its VTK files.
    states = sorted(glob.glob(os.path.join(run, "snapshots", "state-*.pdw")))
    steps = [int(os.path.basename(s)[6:-4]) for s in states]
    expect(len(states) >= 2, f"{len(states)} snapshot states")
    times = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(run, "snapshots", "times.csv")))}
    for step in steps:
        g = h5["snapshots"].get(f"{step:012d}")
        if g is None:
            continue
        expect(int(g.attrs["step"]) == step, f"snapshot {step}: step attribute")
        expect(abs(float(g.attrs["time_s"]) - float(times[step]["time_s"])) <= 1e-9 * max(1, abs(float(g.attrs["time_s"]))),
               f"snapshot {step}: time_s {g.attrs['time_s']} != times.csv {times[step]['time_s']}")
        # The ParaView files, read by VTK, hold the same bodies and the same doubles.
        vtp = read_vtp(os.path.join(run, "snapshots", f"grains-{step:012d}.vtp"))
        bodies = vtp.GetNumberOfPolys()
        grains = g["grains"]
        expect(bodies > 0, f"snapshot {step}: VTK reads no polygons")
        expect(vtp.GetNumberOfPoints() == len(grains["corner_x"]),
               f"snapshot {step}: vtp has {vtp.GetNumberOfPoints()} points, {len(grains['corner_x'])} corners")
        if vtp.GetNumberOfPoints() == len(grains["corner_x"]):
            corners = vtk_to_numpy(vtp.GetPoints().GetData())
            expect((corners[:, 0] == grains["corner_x"][()]).all() and (corners[:, 1] == grains["corner_y"][()]).all(),
                   f"snapshot {step}: vtp corners differ from corner_x, corner_y")
        if bodies == len(grains["tag"]):
            velocity = vtk_to_numpy(vtp.GetCellData().GetArray("velocity"))
            expect((velocity[:, 1] == grains["vy"][()]).all(), f"snapshot {step}: vtp velocity differs from vy")
            expect((vtk_to_numpy(vtp.GetCellData().GetArray("tag")) == grains["tag"][()]).all(),
                   f"snapshot {step}: vtp tags differ")
        expect(len(grains["tag"]) == bodies, f"snapshot {step}: {len(grains['tag'])} bodies, vtp has {bodies}")
        for name in ["x", "y", "angle", "vx", "vy", "omega", "area", "motion"]:
            expect(len(grains[name]) == bodies, f"snapshot {step}: grains/{name} length")
        offsets = grains["corner_offsets"][()]
        expect(len(offsets) == bodies + 1 and offsets[-1] == len(grains["corner_x"]) == len(grains["corner_y"]),
               f"snapshot {step}: corner offsets")
        expect(all(offsets[i + 1] - offsets[i] >= 3 for i in range(bodies)), f"snapshot {step}: polygons")
        cvtp = read_vtp(os.path.join(run, "snapshots", f"contacts-{step:012d}.vtp"))
        contacts = cvtp.GetNumberOfLines()
        if contacts and contacts == len(g["contacts"]["normal_force"]):
            expect((vtk_to_numpy(cvtp.GetCellData().GetArray("normal_force")) == g["contacts"]["normal_force"][()]).all(),
                   f"snapshot {step}: vtp normal_force differs")
        for name in ["tag_a", "tag_b", "point_x", "point_y", "normal_x", "normal_y", "normal_force",
                     "tangential_force"]:
            expect(len(g["contacts"][name]) == contacts, f"snapshot {step}: contacts/{name}: {len(g['contacts'][name])} != {contacts}")
    summary_grains = None
    try:
        import json
        summary_grains = json.load(open(os.path.join(run, "summary.json"))).get("grains")
    except (OSError, ValueError):
        pass
    if summary_grains is not None and steps:
        last = h5["snapshots"][f"{steps[-1]:012d}"]["grains"]
        dynamic = int((last["motion"][()] == 0).sum())
        expect(dynamic == summary_grains, f"last snapshot: {dynamic} grains, summary.json {summary_grains}")

for f in failures:
    print(f)
sys.exit(1 if failures else 0)
PYEOF
}

result=$(check_h5 $D/run.h5 $D 2>&1)
check "run.h5 holds the run directory's data: ${result}" test -z "$result"

note "an existing output is replaced, no temporary left"
echo "not an HDF5 file" >other.h5
polydem export $D --hdf5 --out other.h5
expect_status 0 "export --out other.h5 over an existing file"
result=$(check_h5 other.h5 $D 2>&1)
check "other.h5 replaced by the export: ${result}" test -z "$result"
check "no temporary left beside the output" test -z "$(compgen -G '*.tmp')"

note "bad input"
mkdir -p not-a-run
expect_user_error "a missing run directory" "no-such-dir" -- export no-such-dir --hdf5
expect_user_error "a folder without run.toml" "not-a-run" "not a run directory" -- export not-a-run --hdf5
expect_user_error "export without a format" "--hdf5" -- export $D

note "libhdf5 is loaded by the exporter only"
EXPORTER=$(dirname "$POLYDEM")/polydem-export-hdf5
check "polydem-export-hdf5 is built beside polydem" test -x "$EXPORTER"
if command -v ldd >/dev/null; then
  check "polydem does not link libhdf5" bash -c "! ldd '$POLYDEM' | grep -q libhdf5"
  check "polydem-export-hdf5 links libhdf5" bash -c "ldd '$EXPORTER' | grep -q libhdf5"
fi

note "a polydem without its exporter beside it"
mkdir -p lonely
cp "$POLYDEM" lonely/polydem
"$WORK/lonely/polydem" export $D --hdf5 --out lonely.h5 >"$WORK/last.out" 2>"$WORK/last.err"
RC=$?
expect_status 1 "export without polydem-export-hdf5 is a run failure"
expect_stderr "lonely/polydem-export-hdf5: the HDF5 exporter is missing" "the missing exporter is named"
check "nothing written without the exporter" test ! -e lonely.h5
rm -rf lonely

finish
