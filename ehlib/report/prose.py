"""Words that judge numbers, made from the numbers.

A sentence of the book that says "every", "none", "most", "better", "lower", "reproduces" or
gives a count is true of the numbers it was written beside; when a study is regenerated the
numbers change and a typed judgement goes stale without a sound. So the chapters do one of two
things with such a word:

* **say it from the numbers**: the word is produced here (:func:`count`, :func:`compare`,
  :func:`share_word`, :func:`verdict_words`) and glued into the prose, so that it changes with
  them;
* **guard it**: where the sentence is written out, a check beside it (:func:`require`) stops the
  notebook, naming the sentence, as soon as the numbers no longer support it.

Both are plain functions of plain numbers.
"""
from __future__ import annotations

import math

from .._jit import rounding


class ClaimNoLongerHolds(AssertionError):
    """A sentence of the book is no longer supported by the numbers it stands beside."""


def require(condition, sentence):
    """Stop (raise :class:`ClaimNoLongerHolds`) unless ``condition`` is true.

    ``sentence`` is the sentence of the prose the condition supports, quoted in the error so
    that whoever regenerated the numbers knows which words to rewrite. Returns None.

    >>> from ehlib.report.prose import require

    >>> require(3 < 4, "three is less than four")
    >>> require(5 < 4, "five is less than four")
    Traceback (most recent call last):
    ...
    ehlib.report.prose.ClaimNoLongerHolds: the prose says "five is less than four", and the numbers no longer support it: rewrite the sentence or the check
    """
    if not isinstance(sentence, str) or not sentence.strip():
        raise ValueError("sentence: expected the sentence the condition supports, a non-empty str")
    if not bool(condition):
        raise ClaimNoLongerHolds(f'the prose says "{sentence}", and the numbers no longer support '
                                 "it: rewrite the sentence or the check")


def require_same_draws(condition, sentence):
    """:func:`require` for a sentence that holds of the studies' own draws: that a chapter's
    seed 0 *is* the seed study's seed 0, to the digit. Under ``EHLIB_ROUNDING=perturbed``
    (:mod:`ehlib._libm`) every run is another draw of its seed's noise, the sentence is not
    about that run, and nothing is checked. Returns whether the check was made.

    >>> from ehlib.report.prose import require_same_draws
    >>> require_same_draws(True, "seed 0 of this chapter is seed 0 of the seed study")
    True
    """
    if rounding() != "exact":
        if not isinstance(sentence, str) or not sentence.strip():
            raise ValueError("sentence: expected the sentence the condition supports, a "
                             "non-empty str")
        return False
    require(condition, sentence)
    return True


def _count_args(k, n):
    for name, value in (("k", k), ("n", n)):
        if isinstance(value, bool) or not float(value).is_integer():
            raise ValueError(f"{name}: expected a whole number, got {value!r}")
    k, n = int(k), int(n)
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"k: expected 0 <= k <= n with n >= 1, got k={k}, n={n}")
    return k, n


def count(k, n, noun="seeds"):
    """``k`` of ``n`` in words: "all 20 seeds", "none of the 20 seeds", "17 of the 20 seeds"
    ("the one seed" / "both seeds" for n of 1 and 2).

    >>> from ehlib.report.prose import count

    >>> count(20, 20), count(0, 20), count(17, 20), count(2, 2, "rigs")
    ('all 20 seeds', 'none of the 20 seeds', '17 of the 20 seeds', 'both rigs')
    """
    k, n = _count_args(k, n)
    if n == 1:
        return f"the one {noun.rstrip('s')}" if k else f"not the one {noun.rstrip('s')}"
    if k == n:
        return f"both {noun}" if n == 2 else f"all {n} {noun}"
    if k == 0:
        return f"neither of the two {noun}" if n == 2 else f"none of the {n} {noun}"
    return f"{k} of the {n} {noun}"


def share_word(k, n):
    """A quantifier for ``k`` of ``n``: "every", "most", "half", "a minority of", "none of"
    (most: more than half; half: exactly half).

    >>> from ehlib.report.prose import share_word

    >>> share_word(5, 5), share_word(4, 5), share_word(2, 4), share_word(1, 5), share_word(0, 5)
    ('every', 'most', 'half', 'a minority of', 'none of')
    """
    k, n = _count_args(k, n)
    if k == n:
        return "every"
    if k == 0:
        return "none of"
    if 2 * k == n:
        return "half"
    return "most" if 2 * k > n else "a minority of"


def compare(a, b, lower="lower", higher="higher", same="the same as", within=0.0):
    """How ``a`` stands against ``b``: ``lower`` if a < b - within, ``higher`` if a > b + within,
    else ``same`` (``within`` is the noise, or the precision the prose shows them at).

    >>> from ehlib.report.prose import compare

    >>> compare(17, 21), compare(21, 17), compare(17.2, 17.4, within=0.5)
    ('lower', 'higher', 'the same as')
    >>> compare(0.9, 1.2, lower="better", higher="worse")
    'better'
    """
    for name, value in (("a", a), ("b", b), ("within", within)):
        if isinstance(value, bool) or not math.isfinite(float(value)):
            raise ValueError(f"{name}: expected a finite number, got {value!r}")
    if within < 0:
        raise ValueError(f"within: expected >= 0, got {within!r}")
    if a < b - within:
        return lower
    if a > b + within:
        return higher
    return same


def stability_said(radius, on, margin=0.02):
    """A loop's lifted spectral radius ``radius`` on ``on`` (a model) as the prose says it, by
    the rule :func:`ehlib.core.stability.verdict` applies (stable below 1 - ``margin``, unstable
    above 1 + ``margin``, else too close to 1 to tell), with the radius.

    >>> from ehlib.report.prose import stability_said
    >>> stability_said(0.989, "its own model"), stability_said(1183.2, "the validation model")
    ('too close to 1 to tell on its own model (radius 0.989)', 'unstable on the validation model (radius 1183)')
    """
    r = float(radius)
    if math.isnan(r) or r < 0:
        raise ValueError(f"radius: expected a number >= 0, got {radius!r}")
    digits = 3
    while digits < 6 and r != 1 and round(r, digits) == 1:
        digits += 1                            # the digits that tell it from 1
    shown = f"{r:.{digits}f}" if r < 10 else f"{r:.4g}"
    if r < 1 - margin:
        return f"stable on {on} (radius {shown})"
    if r > 1 + margin:
        return f"unstable on {on} (radius {shown})"
    return f"too close to 1 to tell on {on} (radius {shown})"


def verdict_words(verdict):
    """A ledger direction verdict (:mod:`ehlib.report.ledger`) as the prose says it.

    >>> from ehlib.report.prose import verdict_words

    >>> verdict_words("undecided")
    'is undecided (the interval over seeds reaches across the threshold)'
    """
    known = {"holds": "holds", "holds in part": "holds in part",
             "does not hold": "does not hold",
             "undecided": "is undecided (the interval over seeds reaches across the threshold)",
             "no material effect": "has no material effect (the interval lies within the "
                                   "claim's equivalence margin)",
             "not applicable": "is not applicable (its premise fails on most seeds)",
             "not testable here": "is not testable here (the rig lacks the claim's cause)"}
    if verdict not in known:
        raise ValueError(f"verdict: expected one of {', '.join(known)}, got {verdict!r}")
    return known[verdict]


def tally(verdicts, noun="claims", mark="*"):
    """How many of ``verdicts`` (ledger direction or size verdicts) are each verdict, in words,
    most frequent first, each wrapped in ``mark`` ("" for glued text, which is shown as it is):
    "*holds* for 7 of the 9 claims, *holds in part* for 1, *undecided* for 1".

    >>> from ehlib.report.prose import tally
    >>> tally(["holds", "holds", "undecided"])
    '*holds* for 2 of the 3 claims, *undecided* for 1'
    >>> tally(["matches the paper", "not comparable"], mark="")
    'matches the paper for 1 of the 2 claims, not comparable for 1'
    """
    verdicts = list(verdicts)
    if not verdicts:
        raise ValueError("verdicts: expected at least one verdict")
    sizes = ("matches the paper", "above the paper's value", "below the paper's value",
             "not comparable")
    counts = {}
    for v in verdicts:
        if v not in sizes:
            verdict_words(v)                   # a known verdict, or an error naming it
        counts[v] = counts.get(v, 0) + 1
    ranked = sorted(counts.items(), key=lambda kv: -kv[1])
    first, k = ranked[0]
    parts = [f"{mark}{first}{mark} for {count(k, len(verdicts), noun)}"]
    parts += [f"{mark}{v}{mark} for {n}" for v, n in ranked[1:]]
    return ", ".join(parts)


def claim_said(verdict, holds, fails, undecided, k=None, n=None, mark="*", size=""):
    """What a sentence says of a claim, chosen by its ledger direction verdict, with the verdict
    after it.

    ``holds`` is the clause when the claim holds (also said, with the count of ``k`` of ``n``
    seeds, when it holds in part), ``fails`` when it does not hold or has no material effect,
    and ``undecided`` when the interval over seeds reaches across the threshold. A claim that is
    not testable here or not applicable is said to be not judged, its brackets saying why. The
    prose then never asserts what its verdict in brackets denies; after a clause that denies the claim, the
    bracket says that it is the claim that does not hold ("(the claim *does not hold*)").
    ``mark`` wraps the verdict (Markdown's italics by default; "" for glued text, which is shown
    as it is); ``size``, the size verdict's clause (:func:`ehlib.report.ledger.size_said`), goes
    into the same brackets.

    >>> from ehlib.report.prose import claim_said

    >>> claim_said("holds in part", "its second iteration improves it further",
    ...            "its second iteration does not improve it", "its second iteration changes it "
    ...            "by less than the spread over seeds", k=14, n=20)
    'its second iteration improves it further on 14 of the 20 seeds (*holds in part*)'
    >>> claim_said("undecided", "it tracks better", "it does not track better",
    ...            "it tracks no measurably better")
    'it tracks no measurably better (*undecided*)'
    >>> claim_said("no material effect", "it tracks better", "it does not track better",
    ...            "it tracks no measurably better", size="size: *matches the paper*")
    'it does not track better (*no material effect*; size: *matches the paper*)'
    >>> claim_said("not applicable", "it tracks better", "it does not track better",
    ...            "it tracks no measurably better")
    'whether it tracks better is not judged (the claim is *not applicable*: its premise fails on most seeds)'
    """
    verdict_words(verdict)                     # a known verdict, or an error naming it
    for name, text in (("holds", holds), ("fails", fails), ("undecided", undecided)):
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{name}: expected the clause the prose says, a non-empty str")
    extra = f"; {size}" if size else ""
    if verdict == "holds":
        return f"{holds} ({mark}holds{mark}{extra})"
    if verdict == "holds in part":
        if k is None or n is None:
            raise ValueError("k, n: a claim that holds in part is said with its count of seeds")
        return f"{holds} on {count(k, n)} ({mark}holds in part{mark}{extra})"
    if verdict == "does not hold":
        return f"{fails} (the claim {mark}does not hold{mark}{extra})"
    if verdict == "no material effect":
        return f"{fails} ({mark}no material effect{mark}{extra})"
    if verdict in ("not applicable", "not testable here"):
        why = verdict_words(verdict).split(" (", 1)[1].rstrip(")")
        return f"whether {holds} is not judged (the claim is {mark}{verdict}{mark}: {why})"
    return f"{undecided} ({mark}undecided{mark}{extra})"


def seed_ranges(seeds):
    """Whole numbers as runs: "0-19", "0-2", "3, 4", "100-119, 200"; a run of three or more is
    written first-last.

    >>> from ehlib.report.prose import seed_ranges

    >>> seed_ranges(range(20)), seed_ranges((0, 1, 2)), seed_ranges((5, 100, 101, 102, 7))
    ('0-19', '0-2', '5, 7, 100-102')
    """
    values = sorted({int(s) for s in seeds})
    if not values:
        raise ValueError("seeds: expected at least one seed")
    runs, start = [], values[0]
    for a, b in zip(values, values[1:] + [None]):
        if b != a + 1:
            runs.append((start, a))
            start = b
    return ", ".join(f"{a}-{b}" if b - a >= 2 else (f"{a}, {b}" if b > a else f"{a}")
                     for a, b in runs)


def ratio_words(v):
    """A ratio as the tables and the prose show it: two decimals, "no result" where there is
    none (infinite or NaN).

    >>> from ehlib.report.prose import ratio_words

    >>> ratio_words(0.531), ratio_words(float("inf"))
    ('0.53', 'no result')
    """
    return f"{v:.2f}" if math.isfinite(v) else "no result"
