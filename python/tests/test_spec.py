"""Specs and synthesis: Slugs' formats in, Slugs' JSON strategies out."""

import pytest

import mend
from conftest import DATA

BENCH = DATA / "benchmarks"


def expected_strategies():
    """(spec, Slugs' JSON strategy, mode) for every strategy Slugs wrote for the corpus."""
    root = BENCH / "expected"
    out = []
    for p in sorted(root.rglob("*.json")):
        for suffix, mode in ((".standard.json", "standard"), (".cooperative.json", "cooperative")):
            if p.name.endswith(suffix):
                rel = p.parent.relative_to(root)
                base = DATA if rel.parts[0] == "fixtures" else BENCH
                out.append((base / rel / p.name[: -len(suffix)], p, mode))
    return out


EXPECTED = expected_strategies()


def test_the_corpus_has_slugs_strategies():
    assert len(EXPECTED) == 59


@pytest.mark.parametrize("spec,expected,mode", EXPECTED, ids=[f"{s.name}-{m}" for s, _, m in EXPECTED])
def test_strategies_are_byte_identical_to_slugs(spec, expected, mode):
    strategy = mend.Spec.load(spec).synthesize(mode)
    assert strategy.to_slugs_json() == expected.read_text()


def test_strategy_json_equals_the_cli(cli, tmp_path):
    spec = DATA / "recover/example1.structuredslugsplus"
    out = tmp_path / "s.json"
    cli("synth", "--explicitStrategy", "--jsonOutput", "--cooperativeGR1Strategy", spec, out)
    assert mend.Spec.load(spec).synthesize("cooperative").to_slugs_json() == out.read_text()


def test_nodes_carry_their_valuations_rank_and_successors():
    spec = mend.Spec.load(DATA / "recover/example1.structuredslugsplus")
    strategy = spec.synthesize("cooperative")
    assert len(strategy) == len(strategy.nodes) > 0
    first = strategy[0]
    assert set(first.inputs) == set(spec.inputs)
    assert set(first.outputs) == set(spec.outputs)
    assert first.inputs["p_robot_assm"] is True
    for node in strategy.nodes:
        assert all(0 <= s < len(strategy) for s in node.successors)
        assert node.rank == 0  # one goal
    assert strategy[-1].id == len(strategy) - 1
    with pytest.raises(IndexError):
        strategy[len(strategy)]


def test_sections_and_variables_are_readable():
    spec = mend.Spec.load(DATA / "recover/example1.structuredslugsplus")
    assert spec.format == "structuredslugsplus"
    assert "move1" in spec.outputs and "p_obs_wlkwy" in spec.inputs
    assert "p_robot_load" in spec.sections["SYS_LIVENESS"]
    assert "p_obs_wlkwy -> p_obs_wlkwy'" in spec.sections["ENV_TRANS_HARD"]


def test_printing_and_parsing_again_gives_the_same_spec():
    for path in (DATA / "recover/example1.structuredslugsplus", BENCH / "slugs-examples/firefighting.slugsin"):
        spec = mend.Spec.load(path)
        text = spec.to_string()
        again = mend.Spec.parse(text, format=spec.format)
        assert again.to_string() == text
        assert again.synthesize().to_slugs_json() == spec.synthesize().to_slugs_json()


def test_slugsin_is_printed_from_structured_text():
    spec = mend.Spec.parse("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a'\n", format="structuredslugs")
    slugsin = spec.to_string("slugsin")
    assert mend.Spec.parse(slugsin, format="slugsin").is_realizable()


def test_unrealizable_specs_raise_with_an_explanation():
    spec = mend.Spec.parse(
        "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a'\n[SYS_LIVENESS]\nb\n", format="structuredslugs"
    )
    assert not spec.is_realizable()
    with pytest.raises(mend.Unrealizable) as raised:
        spec.synthesize()
    assert raised.value.explanation
    assert raised.value.explanation in str(raised.value)
    assert spec.explain() == raised.value.explanation
    assert isinstance(raised.value, mend.MendError)


def test_the_modes_decide_as_slugs_does():
    # Slugs: realizable in standard mode, unrealizable in cooperative mode (MANIFEST.tsv).
    spec = mend.Spec.load(DATA / "fixtures/env_repair/three_violations/spec.slugsin")
    assert spec.is_realizable("standard")
    assert not spec.is_realizable("cooperative")
    with pytest.raises(ValueError, match="unknown mode"):
        spec.is_realizable("fast")


def test_parse_errors_carry_file_line_and_column():
    with pytest.raises(mend.ParseError) as raised:
        mend.Spec.parse("[INPUT]\na\n[ENV_TRANS]\na &&\n", format="structuredslugs", file="task.structuredslugs")
    e = raised.value
    assert (e.file, e.line, e.column) == ("task.structuredslugs", 4, 5)
    assert "expected" in e.message
    assert str(e).startswith("task.structuredslugs:4:5: ")


def test_a_spec_file_error_names_the_file(tmp_path):
    bad = tmp_path / "bad.structuredslugs"
    bad.write_text("[INPUT]\nx\n\n[SYS_TRANS]\ny'\n")
    with pytest.raises(mend.ParseError) as raised:
        mend.Spec.load(bad)
    assert raised.value.file == str(bad)
    assert raised.value.line == 5
    with pytest.raises(FileNotFoundError):
        mend.Spec.load(tmp_path / "missing.slugsin")
    with pytest.raises(ValueError, match="cannot tell the format"):
        mend.Spec.load(tmp_path / "spec.txt")
    with pytest.raises(ValueError, match="unknown spec format"):
        mend.Spec.parse("", format="yaml")
