"""The repository stands on its own: no tracked file points at design notes outside it.

The contract is docs/reference/contract.md; a clone has nothing beside it."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUTSIDE = ("../" + "shared", "shared/" + "DESIGN")   # split, so this file does not match itself
SKIPPED_DIRS = {".git", ".venv", "build", "install", "log", "out", "bags", "__pycache__"}


def repository_files() -> list[Path]:
    """The tracked files (``git ls-files``), or every file of the tree outside a git checkout."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        return [ROOT / name for name in out.decode().split("\0") if name]
    except (OSError, subprocess.CalledProcessError):
        return [p for p in ROOT.rglob("*") if p.is_file() and not SKIPPED_DIRS & set(p.relative_to(ROOT).parts)]


def test_no_file_refers_outside_the_repository():
    files = [p for p in repository_files() if p.is_file()]
    assert len(files) > 100 and ROOT / "fatigue_dhm_ros" / "messages" / "contract.py" in files
    found = []
    for path in files:
        text = path.read_bytes().decode("utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            if any(s in line for s in OUTSIDE):
                found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not found, "references outside the repository (use docs/reference/contract.md):\n" + "\n".join(found)


def test_the_contract_page_names_every_topic_label_and_metadata_key():
    """docs/reference/contract.md keeps up with messages/contract.py and provenance.run_metadata."""
    from fatigue_dhm_ros import messages
    from fatigue_dhm_ros.core.bagio.bag import META_PREFIX
    from fatigue_dhm_ros.core.bagio.check import REQUIRED_METADATA
    from fatigue_dhm_ros.core.runtime.provenance import run_metadata

    page = (ROOT / "docs" / "reference" / "contract.md").read_text()
    for topic, spec in messages.SPECS.items():
        assert f"`{topic}`" in page and spec.msgtype.replace("/msg/", "/") in page, topic
        for label, size in zip(spec.labels or (), spec.shape() if spec.labels else ()):
            assert f"`{label}` {size if size is not None else ''}" in page, (topic, label)
    for topic, msgtype in messages.VIEWER_TOPICS.items():
        assert f"`{topic.replace('{body}', '<body>')}" in page and msgtype.replace("/msg/", "/") in page, topic
    keys = set(run_metadata({}, scenario="x", source="y", namespace="/a", task_stop={})) | set(REQUIRED_METADATA)
    for key in keys:
        assert f"`{META_PREFIX}{key}`" in page, key
    assert "data_offset = 2" in page and "`data[0]`" in page and "`data[1]`" in page
