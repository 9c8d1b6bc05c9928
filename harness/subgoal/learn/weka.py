"""Import of WEKA M5P models from the text WEKA prints (the paper's models were learned with it).

The text has a tree in which each line is `|   `-indented once per level,

    x0 <= 5.015 :
    |   x1 <= 5.1 : LM1 (172/3.214%)
    |   x1 >  5.1 : LM2 (71/3.761%)
    x0 >  5.015 : LM3 (1250/8.9%)

(or a single `LM1 (n/e%)` line), followed by the leaf models

    LM num: 1
    y =
        -0.0057 * x0
        + 1.9482 * x1
        - 0.177

WEKA prints thresholds with 3 and coefficients with 4 decimals, so an imported table reproduces
WEKA's predictions to that precision. The text names attributes but does not list them in order,
so the feature order comes from the caller (a data file's header, or --features), or from a
"=== Run information ===" block (Explorer output) when present. Numeric attributes only: a
nominal attribute (WEKA's `attr=a,b` terms) is an error."""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from subgoal.core.model_format import LEAF, ModelTree, Node


class WekaFormatError(ValueError):
    """The text is not M5P output we can read; the message names file and line."""


_HEADER = re.compile(r"^M5 (pruned|unpruned) (model|regression) tree:\s*$")
_SPLIT = re.compile(r"^(?P<indent>(?:\|   )*)(?P<attr>\S.*?) (?P<op><=|>) +(?P<value>\S+) :"
                    r"(?: (?P<leaf>LM(?P<lm>\d+) \([^)]*\)))?\s*$")
_LEAF = re.compile(r"^LM(?P<lm>\d+) \([^)]*\)\s*$")
_LM_NUM = re.compile(r"^LM num: (\d+)\s*$")
_TERM = re.compile(r"^(?P<sign>[-+] )?(?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|NaN|-?Infinity)"
                   r"(?: \* (?P<attr>.+?))?\s*$")
_RULES = re.compile(r"^Number of Rules : (\d+)\s*$")


@dataclass
class WekaModel:
    tree: ModelTree
    feature_names: list[str]
    target: str
    smoothed: bool
    pruned: bool


def run_information_attributes(lines: list[str]) -> list[str] | None:
    """The attribute list of an Explorer-style "=== Run information ===" block, if any."""
    for i, line in enumerate(lines):
        m = re.match(r"^Attributes:\s+(\d+)\s*$", line)
        if m:
            count = int(m.group(1))
            names = [ln.strip() for ln in lines[i + 1:i + 1 + count]]
            if len(names) == count and all(names):
                return names
    return None


def parse_m5p(text: str, source: str = "<text>",
              attributes: list[str] | None = None) -> WekaModel:
    """Parse M5P output. `attributes`: the data set's attribute names in order (the target may
    be among them; it is removed). Raises WekaFormatError naming source and line."""
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if _HEADER.match(ln.strip())), None)
    if start is None:
        raise WekaFormatError(f"{source}: not WEKA M5P output: no 'M5 pruned model tree:' line")
    pruned = "unpruned" not in lines[start]
    i = start + 1
    smoothed = False
    while i < len(lines) and (not lines[i].strip() or lines[i].strip().startswith("(")):
        smoothed = smoothed or lines[i].strip() == "(using smoothed linear models)"
        i += 1
    if i >= len(lines):
        raise WekaFormatError(f"{source}:{start + 1}: model tree header but no tree follows")

    # --- the tree ---------------------------------------------------------------------------
    nodes: list[tuple[str, object]] = []
    pos = i

    def err(line_index: int, what: str) -> WekaFormatError:
        shown = lines[line_index] if 0 <= line_index < len(lines) else ""
        return WekaFormatError(f"{source}:{line_index + 1}: {what}: {shown.strip()!r}")

    def number(text_: str, line_index: int) -> float:
        try:
            value = float(text_)
        except ValueError:
            raise err(line_index, f"{text_!r} is not a number") from None
        if not np.isfinite(value):
            raise err(line_index, f"{text_!r} is not finite")
        return value

    def parse_node(level: int) -> int:
        """Parse the node whose `<=` line is at `pos` (at `level`); return its index."""
        nonlocal pos
        m = _SPLIT.match(lines[pos]) if pos < len(lines) else None
        if not m or m.group("op") != "<=" or len(m.group("indent")) != 4 * level:
            raise err(pos, f"expected a '<=' split at depth {level}")
        attr, value_text = m.group("attr"), m.group("value")
        threshold = number(value_text, pos)
        index = len(nodes)
        nodes.append(("split", (attr, threshold, pos)))
        children = []
        for op in ("<=", ">"):
            m = _SPLIT.match(lines[pos]) if pos < len(lines) else None
            if (not m or m.group("op") != op or len(m.group("indent")) != 4 * level
                    or m.group("attr") != attr or m.group("value") != value_text):
                raise err(pos, f"expected '{attr} {op} {value_text} :' at depth {level}")
            leaf_line = pos
            pos += 1
            if m.group("leaf"):
                children.append(len(nodes))
                nodes.append(("leaf", (int(m.group("lm")), leaf_line)))
            else:
                children.append(parse_node(level + 1))
        nodes[index] = ("split", (attr, threshold, index, children))
        return index

    if _LEAF.match(lines[pos].strip()):
        nodes.append(("leaf", (int(_LEAF.match(lines[pos].strip()).group("lm")), pos)))
        pos += 1
    else:
        parse_node(0)

    # --- the leaf models --------------------------------------------------------------------
    models: dict[int, tuple[dict[str, float], float, int]] = {}
    target: str | None = None
    j = pos
    n_rules = None
    while j < len(lines):
        m = _LM_NUM.match(lines[j].strip())
        r = _RULES.match(lines[j].strip())
        if r:
            n_rules = (int(r.group(1)), j)
        if not m:
            j += 1
            continue
        lm = int(m.group(1))
        lm_line = j
        if lm in models:
            raise err(j, f"LM{lm} defined twice")
        j += 1
        eq = re.match(r"^(?P<target>.+?) =\s*$", lines[j].strip()) if j < len(lines) else None
        if not eq:
            raise err(j, f"expected '<target> =' after 'LM num: {lm}'")
        if target is None:
            target = eq.group("target")
        elif eq.group("target") != target:
            raise err(j, f"target {eq.group('target')!r} differs from {target!r}")
        j += 1
        coefs: dict[str, float] = {}
        intercept = None
        while j < len(lines) and lines[j].strip():
            t = _TERM.match(lines[j].strip())
            if not t or intercept is not None:
                raise err(j, f"expected a term '[+|-] coefficient * attribute' of LM{lm}")
            value = number(t.group("num"), j)
            if t.group("sign") == "- ":
                value = -value
            if t.group("attr") is None:
                intercept = value
            else:
                name = t.group("attr")
                if "=" in name:
                    raise err(j, f"nominal attribute term {name!r} is not supported (numeric "
                                 "features only)")
                if name in coefs:
                    raise err(j, f"attribute {name!r} twice in LM{lm}")
                coefs[name] = value
            j += 1
        if intercept is None:
            raise err(j - 1, f"LM{lm} has no intercept")
        models[lm] = (coefs, intercept, lm_line)
    if not models:
        raise WekaFormatError(f"{source}: no 'LM num:' leaf models after the tree")
    if n_rules is not None and n_rules[0] != len(models):
        raise err(n_rules[1], f"says {n_rules[0]} rules but {len(models)} models are listed")
    assert target is not None

    # --- feature order ----------------------------------------------------------------------
    used = {a for kind, v in nodes if kind == "split" for a in [v[0]]}  # type: ignore[index]
    for coefs, _, _ in models.values():
        used |= set(coefs)
    if attributes is None:
        attributes = run_information_attributes(lines)
    if attributes is None:
        raise WekaFormatError(
            f"{source}: the text does not list the attributes in order; give them (the data "
            f"file's header, or --features a,b,...). Used here: {', '.join(sorted(used))}")
    features = [a for a in attributes if a != target]
    index = {a: k for k, a in enumerate(features)}
    for kind, v in nodes:
        if kind == "split" and v[0] not in index:  # type: ignore[index]
            raise WekaFormatError(f"{source}: split attribute {v[0]!r} is not among the "  # type: ignore[index]
                                  f"features ({', '.join(features)})")
    for lm, (coefs, _, line) in models.items():
        for name in coefs:
            if name not in index:
                raise err(line, f"LM{lm} uses attribute {name!r}, not among the features "
                                f"({', '.join(features)})")

    # --- build the table: preorder, leaf rows in LM order ------------------------------------
    lms = sorted(models)
    row_of = {lm: r for r, lm in enumerate(lms)}
    coef = np.zeros((len(lms), len(features) + 1))
    for lm in lms:
        coefs, intercept, _ = models[lm]
        coef[row_of[lm], 0] = intercept
        for name, value in coefs.items():
            coef[row_of[lm], index[name] + 1] = value
    flat: list[Node] = []

    def emit(k: int) -> int:
        kind, v = nodes[k]
        at = len(flat)
        if kind == "leaf":
            lm, line = v  # type: ignore[misc]
            if lm not in models:
                raise err(line, f"LM{lm} is used in the tree but not defined")
            flat.append(Node(LEAF, 0.0, row_of[lm]))
            return at
        attr, threshold, _, children = v  # type: ignore[misc]
        node = Node(index[attr], threshold)
        flat.append(node)
        node.left = emit(children[0])
        node.right = emit(children[1])
        return at

    emit(0)
    tree = ModelTree(len(features), flat, coef, None, "", features)
    return WekaModel(tree, features, target, smoothed, pruned)
