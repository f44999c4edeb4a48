"""The project documents itself: every repository path its docs, docstrings and comments cite
exists in the repository (no notes kept outside it)."""

import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: a path below one of the project's top-level folders, with a file suffix
CITED = re.compile(r"\b((?:docs|vesiclecore|analysis|workflow|config|tests|\.ci)/[\w./-]*\w\.(?:md|py|"
                   r"smk|yaml|yml|csv|ipynb|rst|sh))\b")
#: paths that name files a run or the workflow writes, a pattern, or a user's example config
GENERATED = re.compile(r"results/|\{|\*|<|config/(my_|other\.)")


def _tracked_text_files():
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=REPO,
                            capture_output=True, text=True, check=True).stdout.split()
    return [REPO / name for name in listed
            if name.endswith((".py", ".md", ".smk", ".yaml", ".rst", ".cff")) or name == "Snakefile"]


def test_every_cited_repository_path_exists():
    missing = []
    for path in _tracked_text_files():
        if not path.is_file():
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
            for cited in CITED.findall(line):
                if GENERATED.search(cited) or (REPO / cited).exists():
                    continue
                missing.append(f"{path.relative_to(REPO)}:{number}: {cited}")
    assert not missing, "\n".join(missing)


def test_no_design_notes_outside_the_repository_are_cited():
    pattern = re.compile(r"\.\./shared|PHYSICS\.md|DATA_MODEL\.md|PERFORMANCE_NOTES\.md|STYLE\.md|"
                         r"literature\.md")
    offending = [f"{path.relative_to(REPO)}:{number}"
                 for path in _tracked_text_files() if path.is_file() and path.name != Path(__file__).name
                 for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
                 if pattern.search(line)]
    assert not offending, offending
