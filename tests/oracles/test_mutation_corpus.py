"""Nothing urdfdom refuses passes kinfk check silently, and kinfk refuses nothing it has no reason to.

The mutation corpus (tests/mutation_corpus.py, seed :data:`~mutation_corpus.SEED`) is judged by
urdfdom 6 (pinocchio's ``buildModelFromXML``), Debian's ``check_urdf`` (urdfdom 3) and
``kinfk check`` (tests/mutation_judges.py). This test judges one variant of every mutation class
(:func:`~mutation_corpus.covering_sample`); ``scripts/compare_validators.py`` judges them all
and writes the counts into docs/validators.md. It asserts:

- every variant urdfdom 6 or pinocchio refuses carries a kinfk finding its base does not have,
  whose rule's rationale (or message) says that urdfdom or pinocchio refuses it;
- every blocking kinfk error is on a variant urdfdom 6 refuses, or is in :data:`BLOCKING_ALLOWED`
  with why its kinematics is undefined;
- urdfdom 3 and 6 disagree exactly on the classes of :data:`URDFDOM3_DIFFERS`.
"""

from __future__ import annotations

import mutation_corpus
import mutation_judges
import pytest
from mutation_judges import Judged

from kinfk.catalogue import RULES

# (mutation class, kinfk code) -> why kinfk refuses to load a file urdfdom 6 and pinocchio build.
BLOCKING_ALLOWED: mutation_judges.Allowlist = {
    # A DTD can rewrite the document (entities, default attributes) and kinfk expands none (billion
    # laughs, XXE): what the file says is not read, so neither are its kinematics.
    ("/:doctype", "xml-doctype"): "a DTD can change what the document says; kinfk never expands one",
    # TinyXML2 reads the first <robot> and ignores a second root element; XML allows one root, so
    # which robot is meant is a guess.
    ("/:second-root", "xml-invalid"): "two root elements: which robot is meant is a guess",
    # <axis/> without xyz: urdfdom leaves the axis (0, 0, 0), and pinocchio's joint then scales
    # instead of rotating (measured: R = cos(q) I); the joint moves about no direction.
    ("/robot/joint/axis/@xyz:removed", "attribute-missing"): "urdfdom reads `<axis/>` as the zero axis, no direction",
    ("/robot/joint/axis:emptied", "attribute-missing"): "urdfdom reads `<axis/>` as the zero axis, no direction",
    ("/robot/joint/axis/@xyz:zero", "axis-zero"): "a zero axis is no direction to move about (pinocchio scales by cos q)",
    # quat_xyzw="0 0 0 0" (URDF 1.1): urdfdom puts the identity in its place (measured in pinocchio), a guess.
    ("/robot/joint/origin/@quat_xyzw:zero", "quat-zero"): "a zero quaternion is no rotation (urdfdom guesses the identity)",
}

# Mutation class -> the judges that alone refuse it, over bases both urdfdom versions load (urdfdom
# 3 refuses a file of version 1.2: the spec_12 base and all its variants).
URDFDOM3_DIFFERS = {
    # TinyXML2 in urdfdom 3 reads past text after the root element, urdfdom 6's refuses it.
    "/:text-after-root": {"urdfdom 6"},
    # urdfdom reads negative limits and friction in a version 1.0 file; pinocchio's bounds cross.
    "/robot/joint/limit/@effort:negated": {"pinocchio"},
    "/robot/joint/limit/@velocity:negated": {"pinocchio"},
    "/robot/joint/dynamics/@friction:negated": {"pinocchio"},
}


@pytest.fixture(scope="module")
def judged(tmp_path_factory: pytest.TempPathFactory) -> list[Judged]:
    sample = mutation_corpus.covering_sample(mutation_corpus.corpus())
    folder = tmp_path_factory.mktemp("mutations")
    return mutation_judges.judge(sample, folder, with_urdfdom3=not mutation_judges.urdfdom3_available())


def _shown(rows: list[str], limit: int = 25) -> str:
    return "\n".join(rows[:limit] + ([f"... and {len(rows) - limit} more"] if len(rows) > limit else []))


def test_the_corpus_is_reproducible_and_the_sample_covers_every_class() -> None:
    variants = mutation_corpus.corpus()
    assert len(variants) > 5000
    again = mutation_corpus.corpus()
    assert [(v.id, v.text) for v in again] == [(v.id, v.text) for v in variants]
    other = mutation_corpus.corpus(seed=mutation_corpus.SEED + 1)
    assert {v.id for v in other} != {v.id for v in variants}  # the seed draws the robot files' elements
    sample = mutation_corpus.covering_sample(variants)
    assert {v.mutation_class for v in sample} == {v.mutation_class for v in variants}
    assert [v.id for v in sample] == [v.id for v in mutation_corpus.covering_sample(again)]


def test_the_bases_load_everywhere(judged: list[Judged]) -> None:
    """A variant's verdicts mean something only against bases every judge reads."""
    for j in judged:
        assert not any(f.severity == "error" for f in j.findings if f not in j.new), (j.variant.base, j.findings)
        if j.base_urdfdom3 is not None and j.variant.base != "spec_12":  # urdfdom 3 refuses version 1.2
            assert not j.base_urdfdom3.refuses, (j.variant.base, j.base_urdfdom3)


def test_kinfk_never_crashes_and_urdfdom_answers(judged: list[Judged]) -> None:
    crashes = [f"{j.variant.id}: {f.message}" for j in judged for f in j.findings if f.code == "crash"]
    assert not crashes, _shown(crashes)
    silent = [j.variant.id for j in judged if j.urdfdom6.verdict in ("crashes", "hangs")]
    assert not silent, _shown(silent)


def test_every_variant_urdfdom_refuses_has_a_finding_that_says_so(judged: list[Judged]) -> None:
    missed = sorted(mutation_judges.misses(judged), key=lambda j: bool(j.new))  # the silent ones first
    rows = [
        f"{j.variant.id}: urdfdom 6 {j.urdfdom6.verdict} ({j.urdfdom6.message[:100]}); kinfk {[f.code for f in j.new]}"
        for j in missed
    ]
    assert not missed, f"{len(missed)} variants urdfdom 6 refuses without a kinfk finding that says so:\n" + _shown(rows)
    assert sum(j.urdfdom6.refuses for j in judged) > len(judged) // 4  # the corpus does reach urdfdom's refusals


def test_every_blocking_error_is_refused_by_urdfdom_or_allowed(judged: list[Judged]) -> None:
    unrefused = mutation_judges.blocking_unrefused(judged)
    rows = [
        f"{j.variant.id}: urdfdom 6 {j.urdfdom6.verdict}; kinfk {f.code}: {f.message}"
        for j, f in unrefused
        if (j.variant.mutation_class, f.code) not in BLOCKING_ALLOWED
    ]
    assert not rows, f"{len(rows)} blocking kinfk errors on files urdfdom 6 builds:\n" + _shown(rows)


def test_the_allowlist_names_blocking_rules_and_classes_of_the_corpus() -> None:
    classes = {v.mutation_class for v in mutation_corpus.corpus()}
    for (mutation_class, code), why in BLOCKING_ALLOWED.items():
        assert mutation_class in classes, mutation_class
        assert RULES[code].severity == "error" and RULES[code].blocks != "no", code
        assert why


def test_urdfdom3_and_urdfdom6_differ_where_listed(judged: list[Judged]) -> None:
    if reason := mutation_judges.urdfdom3_available():
        pytest.skip(reason)
    differs = mutation_judges.urdfdom_differences(judged)
    judged_classes = {j.variant.mutation_class for j in judged if j.base_urdfdom3 is not None and not j.base_urdfdom3.refuses}
    assert set(URDFDOM3_DIFFERS) <= judged_classes  # the sample judges each listed class on a base both read
    assert differs == URDFDOM3_DIFFERS
