"""The documentation's examples are real: every mission in the README and the tutorials is a
mission the launcher accepts (checked as the launcher checks a file before take-off), the
study of the studies page is a study the study command accepts, and every `make` target the
pages name exists."""
import glob
import os
import re

import pytest
import yaml

from router.mission import check_mission
from swarm_bringup.study.spec import load_study

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
PAGES = [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "**", "*.md"), recursive=True))


def yaml_blocks(path):
    text = open(path).read()
    return [yaml.safe_load(b) for b in re.findall(r"```yaml\n(.*?)```", text, re.S)]


MISSIONS = [(os.path.relpath(p, ROOT), i, doc) for p in PAGES for i, doc in enumerate(yaml_blocks(p))
            if isinstance(doc, dict) and "subswarm_uavs" in doc]


def test_the_pages_hold_missions_to_check():
    assert len(MISSIONS) >= 3, [m[:2] for m in MISSIONS]


@pytest.mark.parametrize("page, index, doc", MISSIONS, ids=[f"{p}#{i}" for p, i, _ in MISSIONS])
def test_every_mission_of_the_docs_is_accepted(tmp_path, page, index, doc):
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(doc))
    check_mission(str(path))


def test_the_studies_page_study_is_accepted(tmp_path):
    [doc] = [d for d in yaml_blocks(os.path.join(ROOT, "docs", "studies.md")) if isinstance(d, dict) and "draws" in d]
    path = os.path.join(ROOT, "config", "studies", "docs_example.yaml")       # its paths are config/studies'
    try:
        with open(path, "w") as handle:
            yaml.safe_dump(doc, handle)
        study = load_study(path)
    finally:
        os.remove(path)
    assert study.points() and study.missions[0].path.endswith("config/missions/default.yaml")


def test_every_make_target_the_pages_name_exists():
    targets = set(re.findall(r"^([a-z][a-z0-9-]*):", open(os.path.join(ROOT, "Makefile")).read(), re.M))
    named = {t for p in PAGES for t in re.findall(r"`make ([a-z][a-z0-9-]*[a-z0-9])\b(?!-\*)", open(p).read())}
    assert named and named <= targets, sorted(named - targets)
