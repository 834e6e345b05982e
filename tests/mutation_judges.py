"""The judges of the mutation corpus (tests/mutation_corpus.py), each run so that a crash is an answer.

- urdfdom 6: ``pinocchio.buildModelFromXML(text)`` (the urdfdom 6 parser inside pinocchio's wheel)
  in long-lived worker subprocesses fed one variant at a time; a worker that dies or hangs is the
  variant's answer ("crashes", "hangs") and is restarted for the next. urdfdom's refusal is the
  ValueError "does not contain a valid URDF model"; any other exception is pinocchio's own; an
  urdfdom ``Error`` on stderr of a model that builds "complains". Variants of a base with a mimic
  are also built with ``mimic=True``.
- urdfdom 3: Debian's ``/usr/bin/check_urdf FILE`` (liburdfdom-tools), a non-zero exit refuses.
- kinfk: ``kinfk.check.check_file`` in this process: every finding, its severity and whether it
  blocks ``kinfk.load``.

The three run at once (two urdfdom 6 workers, two check_urdf threads, kinfk here). The test judges
:func:`mutation_corpus.covering_sample`; ``scripts/compare_validators.py`` judges the whole corpus
and counts with the functions at the end of this module.
"""

from __future__ import annotations

import concurrent.futures
import json
import os
import pathlib
import re
import select
import subprocess
import sys
import threading
from collections.abc import Sequence
from dataclasses import dataclass

from mutation_corpus import Variant, bases

from kinfk.catalogue import RULES
from kinfk.check import check_file

CHECK_URDF_3 = "/usr/bin/check_urdf"
TIMEOUT_S = 10.0  # per variant: no parser takes more than milliseconds on these files
WORKERS = 2  # urdfdom 6 workers, and check_urdf threads
_REFUSAL = "does not contain a valid URDF model"

# The worker: one JSON request per line in, one JSON answer per line out (on a copy of the real
# stdout: urdfdom logs to stdout and stderr, which go to a file read back after each variant).
_WORKER = r"""
import json, os, sys, tempfile
answers = os.fdopen(os.dup(1), "w")
log = tempfile.TemporaryFile()
os.dup2(log.fileno(), 1)
os.dup2(log.fileno(), 2)
import pinocchio

def build(text, mimic):
    os.ftruncate(log.fileno(), 0)
    os.lseek(log.fileno(), 0, 0)
    try:
        pinocchio.buildModelFromXML(text, mimic=mimic) if mimic else pinocchio.buildModelFromXML(text)
        error = None
    except Exception as err:
        error = f"{type(err).__name__}: {err}"
    said = os.pread(log.fileno(), 65536, 0).decode("utf-8", "replace")
    errors = [line.strip() for line in said.splitlines() if line.startswith("Error")]
    return error, errors

for line in sys.stdin:
    request = json.loads(line)
    answer = {"i": request["i"], "plain": build(request["text"], False)}
    if request["mimic"]:
        answer["mimic"] = build(request["text"], True)
    answers.write(json.dumps(answer) + "\n")
    answers.flush()
"""


@dataclass(frozen=True)
class Verdict:
    """One parser's answer: ``accepts``, ``refuses`` (urdfdom refuses the file), ``pinocchio-refuses``
    (urdfdom reads it, pinocchio cannot build it), ``complains`` (an urdfdom error, yet it loads),
    ``crashes`` or ``hangs``; ``message`` is the first thing it said."""

    verdict: str
    message: str = ""

    @property
    def refuses(self) -> bool:
        return self.verdict in ("refuses", "pinocchio-refuses", "crashes", "hangs")


@dataclass(frozen=True)
class Found:
    """A kinfk finding, without its line (lines move when an element is removed or duplicated)."""

    code: str
    severity: str
    blocking: bool
    element: str
    message: str


@dataclass(frozen=True)
class Judged:
    """Every judge's answer for one variant; ``new`` are kinfk's findings its base does not have."""

    variant: Variant
    urdfdom6: Verdict
    urdfdom6_mimic: Verdict | None
    urdfdom3: Verdict | None
    base_urdfdom3: Verdict | None  # urdfdom 3 on the variant's base (it refuses a file of version 1.2)
    findings: tuple[Found, ...]
    new: tuple[Found, ...]


def _u6_verdict(answer: list[object]) -> Verdict:
    error, errors = answer
    assert isinstance(errors, list)
    said = str(errors[0]) if errors else ""
    if error is None:
        return Verdict("complains", said) if errors else Verdict("accepts")
    if _REFUSAL in str(error):
        return Verdict("refuses", said or str(error))
    return Verdict("pinocchio-refuses", str(error).splitlines()[0])


def urdfdom6(texts: Sequence[tuple[str, bool]]) -> list[tuple[Verdict, Verdict | None]]:
    """``buildModelFromXML`` on each (text, with_mimic), in :data:`WORKERS` worker processes."""
    results: list[tuple[Verdict, Verdict | None] | None] = [None] * len(texts)
    chunks = [list(range(len(texts)))[k::WORKERS] for k in range(WORKERS)]
    threads = [threading.Thread(target=_drive, args=(texts, chunk, results)) for chunk in chunks]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(r is not None for r in results)
    return results  # type: ignore[return-value]


def _drive(texts: Sequence[tuple[str, bool]], todo: list[int], results: list[tuple[Verdict, Verdict | None] | None]) -> None:
    """Feed ``todo`` to a worker; a worker that dies or hangs is that variant's answer, and a new
    worker takes the rest."""
    while todo:
        worker = subprocess.Popen(
            [sys.executable, "-c", _WORKER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL
        )
        assert worker.stdin is not None and worker.stdout is not None
        requests = "".join(json.dumps({"i": i, "text": texts[i][0], "mimic": texts[i][1]}) + "\n" for i in todo)
        feeder = threading.Thread(target=_feed, args=(worker.stdin, requests), daemon=True)
        feeder.start()
        done = 0
        while done < len(todo):
            ready, _, _ = select.select([worker.stdout], [], [], TIMEOUT_S)
            line = worker.stdout.readline() if ready else b""
            if not line:
                break
            answer = json.loads(line)
            assert answer["i"] == todo[done]
            mimic = answer.get("mimic")
            results[todo[done]] = (_u6_verdict(answer["plain"]), _u6_verdict(mimic) if mimic else None)
            done += 1
        if done < len(todo):  # the worker died or hangs on todo[done]
            hung = worker.poll() is None
            worker.kill()
            status = Verdict("hangs", f"no answer in {TIMEOUT_S:g} s") if hung else Verdict("crashes", f"exit {worker.wait()}")
            results[todo[done]] = (status, status if texts[todo[done]][1] else None)
            done += 1
        worker.wait()
        feeder.join()
        todo = todo[done:]


def _feed(pipe: object, requests: str) -> None:
    try:
        pipe.write(requests.encode())  # type: ignore[attr-defined]
        pipe.close()  # type: ignore[attr-defined]
    except (BrokenPipeError, ValueError):  # the worker died: the driver restarts it
        pass


def urdfdom3(paths: Sequence[pathlib.Path]) -> list[Verdict]:
    """Debian's ``check_urdf PATH`` on each path, :data:`WORKERS` at a time."""

    def one(path: pathlib.Path) -> Verdict:
        try:
            out = subprocess.run([CHECK_URDF_3, str(path)], capture_output=True, timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            return Verdict("hangs", f"no answer in {TIMEOUT_S:g} s")
        said = [line.strip() for line in (out.stderr + out.stdout).decode("utf-8", "replace").splitlines()]
        errors = [line for line in said if line.startswith("Error")]
        if out.returncode < 0:
            return Verdict("crashes", f"killed by signal {-out.returncode}")
        if out.returncode:
            return Verdict("refuses", errors[0] if errors else f"exit {out.returncode}")
        return Verdict("complains", errors[0]) if errors else Verdict("accepts")

    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        return list(pool.map(one, paths))


def kinfk_findings(path: pathlib.Path) -> tuple[Found, ...]:
    """``check_file``'s findings; an exception is reported as a finding of code ``crash``."""
    try:
        findings = check_file(path)
    except Exception as err:  # a crash is an answer here, and the test fails on it
        return (Found("crash", "error", True, "", f"{type(err).__name__}: {err}"),)
    return tuple(Found(f.code, f.severity, f.blocking, f.location.element, f.message) for f in findings)


def judge(variants: Sequence[Variant], folder: pathlib.Path, with_urdfdom3: bool) -> list[Judged]:
    """Every judge on every variant (written to ``folder``, one file each), all at once."""
    names = list(dict.fromkeys(v.base for v in variants))
    base_paths = [folder / f"base-{name}.urdf" for name in names]
    for name, path in zip(names, base_paths, strict=True):
        path.write_text(bases()[name])
    paths = []
    for k, variant in enumerate(variants):
        path = folder / f"{k:05d}.urdf"
        path.write_bytes(variant.text.encode("utf-8"))
        paths.append(path)
    texts = [(v.text, "<mimic" in v.text) for v in variants]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        u6 = pool.submit(urdfdom6, texts)
        u3 = pool.submit(urdfdom3, [*paths, *base_paths]) if with_urdfdom3 else None
        found = [kinfk_findings(p) for p in paths]
        base_found = {name: set(kinfk_findings(path)) for name, path in zip(names, base_paths, strict=True)}
        plain = u6.result()
        third: list[Verdict | None] = list(u3.result()) if u3 is not None else [None] * (len(paths) + len(names))
    base_u3 = dict(zip(names, third[len(paths) :], strict=True))
    return [
        Judged(v, p[0], p[1], t, base_u3[v.base], f, tuple(x for x in f if x not in base_found[v.base]))
        for v, p, t, f in zip(variants, plain, third[: len(paths)], found, strict=True)
    ]


def urdfdom3_available() -> str:
    """Empty when Debian's check_urdf is installed, else why the urdfdom 3 judge is skipped."""
    if os.access(CHECK_URDF_3, os.X_OK):
        return ""
    return f"{CHECK_URDF_3} is missing (apt-get install liburdfdom-tools)"


# --- what the test and scripts/compare_validators.py assert and count -----------------------------
Allowlist = dict[tuple[str, str], str]  # (mutation class, kinfk code) -> why its kinematics is undefined


def says_urdfdom_refuses(found: Found) -> bool:
    """Whether the finding's rule (its rationale) or its message says urdfdom or pinocchio refuses
    the file: one clause (between semicolons or sentences) naming the parser and its refusal."""
    rule = RULES.get(found.code)
    text = f"{rule.rationale if rule else ''}; {found.message}"
    clauses = re.split(r";|\.\s", text)
    return any(re.search(r"\b(urdfdom|pinocchio)\b", c) and re.search(r"\brefuses?\b", c) for c in clauses)


def misses(judged: Sequence[Judged]) -> list[Judged]:
    """Variants urdfdom 6 (pinocchio) refuses without a new kinfk finding that says so."""
    return [j for j in judged if j.urdfdom6.refuses and not any(says_urdfdom_refuses(f) for f in j.new)]


def blocking_unrefused(judged: Sequence[Judged]) -> list[tuple[Judged, Found]]:
    """Each blocking kinfk finding on a variant urdfdom 6 (pinocchio) builds."""
    return [(j, f) for j in judged if not j.urdfdom6.refuses for f in j.findings if f.blocking]


def urdfdom_differences(judged: Sequence[Judged]) -> dict[str, set[str]]:
    """Mutation class -> which judge alone refuses ("urdfdom 6"; "pinocchio": urdfdom 6 reads it,
    pinocchio cannot build it; "urdfdom 3"), over the variants
    of bases both load: urdfdom 3 refuses a file of version 1.2, so every variant of one."""
    out: dict[str, set[str]] = {}
    for j in judged:
        if j.urdfdom3 is None or j.base_urdfdom3 is None or j.base_urdfdom3.refuses or j.urdfdom6.refuses == j.urdfdom3.refuses:
            continue
        alone = "urdfdom 3" if j.urdfdom3.refuses else "pinocchio" if j.urdfdom6.verdict == "pinocchio-refuses" else "urdfdom 6"
        out.setdefault(j.variant.mutation_class, set()).add(alone)
    return out


def summary(judged: Sequence[Judged], allowed: Allowlist, differs: dict[str, set[str]]) -> str:
    """The corpus's counts in Markdown, for docs/validators.md: verdicts, misses, blocking errors
    (with ``allowed``'s reasons) and where urdfdom 3 and 6 differ (``differs``: the expected classes)."""
    n = len(judged)
    u6 = [j for j in judged if j.urdfdom6.verdict == "refuses"]
    pin = [j for j in judged if j.urdfdom6.verdict == "pinocchio-refuses"]
    odd = [j for j in judged if j.urdfdom6.verdict in ("crashes", "hangs")]
    refused = [j for j in judged if j.urdfdom6.refuses]
    said = [j for j in refused if any(says_urdfdom_refuses(f) for f in j.new)]
    blocking = [j for j in judged if any(f.blocking for f in j.findings)]
    unrefused = blocking_unrefused(judged)
    per_entry: dict[tuple[str, str], int] = {}
    for j, f in unrefused:
        per_entry[(j.variant.mutation_class, f.code)] = per_entry.get((j.variant.mutation_class, f.code), 0) + 1
    outside = sum(count for key, count in per_entry.items() if key not in allowed)
    third = [j for j in judged if j.urdfdom3 is not None]
    rows = [
        f"Judged {n:,} variants of {len({j.variant.base for j in judged})} bases "
        f"({', '.join(sorted({j.variant.base for j in judged}))}):",
        "",
        "| | variants |",
        "|---|---|",
        f"| refused by urdfdom 6 (pinocchio's `buildModelFromXML`: not a valid URDF model) | {len(u6):,} |",
        f"| read by urdfdom 6, refused by pinocchio | {len(pin):,} |",
        f"| urdfdom 6 crashes or hangs | {len(odd):,} |",
    ]
    if third:
        loaded = [j for j in third if j.base_urdfdom3 is not None and not j.base_urdfdom3.refuses]
        rows += [
            f"| refused by urdfdom 3 (`check_urdf`, non-zero exit) | {sum(j.urdfdom3.refuses for j in third if j.urdfdom3):,} |",
            f"| of them on bases urdfdom 3 reads (it refuses a file of version 1.2) | "
            f"{sum(j.urdfdom3.refuses for j in loaded if j.urdfdom3):,} of {len(loaded):,} |",
        ]
    else:
        rows.append(f"| urdfdom 3 | not judged: {urdfdom3_available()} |")
    rows += [
        f"| refused by urdfdom 6 or pinocchio, with a kinfk finding that says so | {len(said):,} |",
        f"| refused by urdfdom 6 or pinocchio, **missed** by kinfk | {len(refused) - len(said):,} |",
        f"| with a blocking kinfk error (`kinfk.load` refuses) | {len(blocking):,} |",
        f"| of those, refused by urdfdom 6 or pinocchio | {sum(j.urdfdom6.refuses for j in blocking):,} |",
        f"| of those, built by pinocchio: allowed below | {sum(per_entry.get(k, 0) for k in allowed):,} blocking errors |",
        f"| of those, built by pinocchio and not allowed | {outside:,} blocking errors |",
        "",
        "Blocking kinfk errors on variants pinocchio builds, each allowed because the file's kinematics is undefined"
        " (or not read):",
        "",
        "| mutation | kinfk rule | variants | why kinfk refuses it |",
        "|---|---|---|---|",
    ]
    rows += [f"| `{c}` | `{code}` | {per_entry.get((c, code), 0)} | {why} |" for (c, code), why in allowed.items()]
    if third:
        measured = urdfdom_differences(judged)
        count = {
            c: sum(1 for j in loaded if j.variant.mutation_class == c and j.urdfdom3 and j.urdfdom6.refuses != j.urdfdom3.refuses)
            for c in measured
        }
        rows += [
            "",
            "Where urdfdom 3 and urdfdom 6 differ (on variants of bases both read): the mutation, who alone refuses it",
            f"({'as' if measured == differs else 'NOT as'} tests/oracles/test_mutation_corpus.py expects):",
            "",
            "| mutation | refused only by | variants |",
            "|---|---|---|",
            *(f"| `{c}` | {', '.join(sorted(who))} | {count[c]} |" for c, who in sorted(measured.items())),
        ]
    return "\n".join(rows)
