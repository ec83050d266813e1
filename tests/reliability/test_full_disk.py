"""A disk that fills while a run writes (issue 18, finding 3: exit 139 inside HDF5, results moved in without
run.json): on a small tmpfs of its own (a private mount namespace, ``unshare``), a run that does not fit ends in
one line and exit 1, leaves no staging folder behind, and the previous result in that folder stays as it was,
run.json and all. Skipped where the platform gives no such mount."""
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))
SMALL = ["--positions", "4", "--points", "6", "--torque", "500", "--cycle", "mesh", "--no-figures"]
LARGE = ["--positions", "512", "--points", "40", "--torque", "300", "1500", "2500", "--cycle", "mesh"]

SCRIPT = """
set -e
mount -t tmpfs -o size=700k tmpfs "$1"
shift
out="$1"; shift
"$@" ltca {small} --out "$out" > "$out.first" 2>&1; echo "first=$?" > "$out.codes"
mkdir -p "$out.keep" && cp -a "$out"/. "$out.keep"/
set +e
"$@" ltca {large} --out "$out" > "$out.second" 2>&1; echo "second=$?" >> "$out.codes"
find "$out" -name '.staging-*' > "$out.staging"
cp -a "$out"/. "$out.after"/ 2>/dev/null || (mkdir -p "$out.after" && cp -a "$out"/. "$out.after"/)
"""


def _digests(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow  # a real small filesystem filled up (about 20 s)
def test_a_full_disk_is_one_line_and_the_previous_result_stays(tmp_path):
    if shutil.which("unshare") is None:
        pytest.skip("no unshare(1): cannot mount a small file system here")
    probe = subprocess.run(["unshare", "--user", "--map-root-user", "--mount", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"no private mount namespace here ({probe.stderr.decode().strip()})")
    mnt = tmp_path / "disk"
    mnt.mkdir()
    record = tmp_path / "rec"  # outside the small disk: what the script saw
    script = SCRIPT.format(small=" ".join(SMALL), large=" ".join(LARGE))
    env = {"HELIXDYN_CACHE": str(tmp_path / "cache"), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    res = subprocess.run(["unshare", "--user", "--map-root-user", "--mount", "sh", "-c",
                          script.replace('"$out.', f'"{record}.'),
                          "sh", str(mnt), str(mnt / "r"), HELIXDYN], capture_output=True, text=True, env=env,
                         timeout=600)
    codes = dict(line.split("=") for line in Path(f"{record}.codes").read_text().split())
    if codes["first"] != "0":
        pytest.skip(f"the small run did not fit the small disk: {Path(f'{record}.first').read_text()[-300:]}")
    second = Path(f"{record}.second").read_text()
    errors = [ln for ln in second.splitlines() if ": error: " in ln]
    assert codes["second"] == "1", (res.stderr, second)
    assert len(errors) == 1 and "no space left on the device" in errors[0] and "Traceback" not in second
    assert "previous results there are unchanged" in errors[0]
    assert Path(f"{record}.staging").read_text().strip() == ""  # no staging folder left
    before, after = _digests(Path(f"{record}.keep")), _digests(Path(f"{record}.after"))
    assert before == after and any(k.endswith("run.json") for k in after)  # the first result, untouched
    run_json = json.loads(next(Path(f"{record}.after").rglob("run.json")).read_text())
    assert run_json["model"]["positions_per_mesh"] == 4
