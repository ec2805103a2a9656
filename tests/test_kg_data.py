"""The TRKG data files: content counts, and the validator rejecting each kind of defect by id."""

import shutil
from pathlib import Path

import pytest
import yaml

from kg import conditions
from kg.facts import EXTRACTED_FACTS
from kg.model import DATA_DIR
from kg.validate import TrkgDataError, load_data, sim_reachable_information, validate_dir


@pytest.fixture(scope="module")
def data():
    return load_data()


def test_shipped_data_is_valid_and_has_the_papers_counts(data):
    _, problems = validate_dir(DATA_DIR)
    assert [p for p in problems if p.severity == "error"] == []
    counts = data.counts()
    assert counts["Scene"] >= 93 and counts["Standard"] >= 92 and counts["Information"] >= 93
    assert len({*data.scenes, *data.standards, *data.information, *data.articles, *data.regulations}) == sum(counts.values())


def test_every_standard_cites_an_article_and_item_where_the_article_has_items(data):
    for std in data.standards.values():
        assert std.cites, std.id
        for cite in std.cites:
            article = data.articles[cite.article]
            items = article.paragraphs[(cite.paragraph or 1) - 1]
            assert not items or cite.item or cite.sentence, (std.id, cite)


def test_the_simulator_scenes_cover_both_maps_and_every_fact_they_need_has_an_extractor(data):
    sims = {s.sim for s in data.scenes.values() if s.sim}
    assert sims == {"intersection", "roundabout"}
    for info_id in sim_reachable_information(data):
        info = data.information[info_id]
        assert info.source == "inference" or info.fact in EXTRACTED_FACTS, info_id


def test_roundabout_entry_standard_is_ir_51_item_2(data):
    std = data.standards["R51.i2"]
    assert (std.cites[0].article, std.cites[0].item) == ("IR-51", 2)
    assert "R51.i2" in data.scenes["SC-O-ENTER-VS-CIRCULATING"].applies


# --- defects: copy the data, break one thing, expect the validator to name it -----------------------
@pytest.fixture
def broken(tmp_path):
    target = tmp_path / "data"
    shutil.copytree(DATA_DIR, target)

    def edit(file: str, change):
        path = target / file
        content = yaml.safe_load(path.read_text())
        change(content)
        path.write_text(yaml.safe_dump(content, allow_unicode=True, sort_keys=False))
        return target

    return edit


def _errors(directory: Path):
    data, problems = validate_dir(directory)
    assert data is None
    return [p for p in problems if p.severity == "error"]


def _item(content, node_id):
    return next(i for i in content["items"] if i["id"] == node_id)


def test_duplicate_id_is_rejected_naming_it(broken):
    def duplicate(content):
        content["items"].append(dict(_item(content, "R52.i3")))
    errors = _errors(broken("standards.yaml", duplicate))
    assert any(p.node == "R52.i3" and p.field == "id" and "duplicate" in p.message for p in errors)


def test_duplicate_id_across_node_kinds_is_rejected(broken):
    def clash(content):
        _item(content, "SC-X-MINOR-VS-MAJOR")["id"] = "R52.i1"
    errors = _errors(broken("scenes.yaml", clash))
    assert any(p.node == "R52.i1" and "duplicate" in p.message and "standards.yaml" in p.message for p in errors)


def test_dangling_applies_edge_is_rejected_naming_scene_and_target(broken):
    def dangle(content):
        _item(content, "SC-O-ENTER-VS-CIRCULATING")["applies"].append("R99.i9")
    errors = _errors(broken("scenes.yaml", dangle))
    assert any(p.node == "SC-O-ENTER-VS-CIRCULATING" and p.field == "applies" and "R99.i9" in p.message
               for p in errors)


def test_dangling_requires_and_cites_edges_are_rejected(broken):
    def dangle(content):
        _item(content, "R52.i4")["requires"].append("RAI-nowhere")
        _item(content, "R52.i4")["cites"].append({"article": "IR-999", "item": 1})
    errors = _errors(broken("standards.yaml", dangle))
    assert any(p.node == "R52.i4" and "RAI-nowhere" in p.message for p in errors)
    assert any(p.node == "R52.i4" and "IR-999" in p.message for p in errors)


def test_standard_without_citation_is_rejected(broken):
    def uncite(content):
        _item(content, "L43.p1")["cites"] = []
    errors = _errors(broken("standards.yaml", uncite))
    assert any(p.node == "L43.p1" and p.field == "cites" and "without citation" in p.message for p in errors)


def test_citation_of_an_itemised_paragraph_must_name_the_item(broken):
    def no_item(content):
        _item(content, "R52.i1")["cites"] = [{"article": "IR-52", "paragraph": 1}]
    errors = _errors(broken("standards.yaml", no_item))
    assert any(p.node == "R52.i1" and "cite the item" in p.message for p in errors)


def test_condition_reading_an_undeclared_fact_or_a_bad_value_is_rejected(broken):
    def bad(content):
        _item(content, "R52.i3")["condition"] = {"all": [{"eq": ["self.colour", "red"]}, {"eq": ["self.turn", "lfet"]}]}
    errors = _errors(broken("standards.yaml", bad))
    assert any(p.node == "R52.i3" and "self.colour" in p.message for p in errors)
    assert any(p.node == "R52.i3" and "'lfet'" in p.message for p in errors)


def test_condition_must_only_read_facts_the_standard_requires(broken):
    def unrequired(content):
        _item(content, "R52.i4")["condition"] = {"eq": ["self.reversing", True]}
    errors = _errors(broken("standards.yaml", unrequired))
    assert any(p.node == "R52.i4" and p.field == "requires" and "RAI-reversing" in p.message for p in errors)


def test_simulator_scene_without_identify_is_rejected(broken):
    def unidentify(content):
        _item(content, "SC-O-REAR-END-RING")["identify"] = None
    errors = _errors(broken("scenes.yaml", unidentify))
    assert any(p.node == "SC-O-REAR-END-RING" and p.field == "identify" for p in errors)


def test_information_retrievable_by_a_simulator_scene_needs_an_extractor(broken):
    def rename(content):
        _item(content, "RAI-turn")["fact"] = "manoeuvre_word"
    errors = _errors(broken("information.yaml", rename))
    # the fact rename also breaks conditions; the coverage rule must still name the node
    assert any(p.node in ("R52.i3", "SC-X-LEFT-VS-ONCOMING-STRAIGHT") and "self.turn" in p.message for p in errors)


def test_schema_violation_names_the_node_and_field(broken):
    def bad_role(content):
        _item(content, "L42.p1")["role"] = "advisory"
    errors = _errors(broken("standards.yaml", bad_role))
    assert any(p.node == "L42.p1" and p.field == "role" for p in errors)


def test_load_data_raises_with_every_error(broken):
    def two(content):
        _item(content, "L43.p1")["cites"] = []
        _item(content, "L35")["cites"] = []
    with pytest.raises(TrkgDataError) as caught:
        load_data(broken("standards.yaml", two))
    assert "L43.p1" in str(caught.value) and "L35" in str(caught.value)


# --- the condition language ----------------------------------------------------------------------
def _lookup(values):
    return lambda ref: values.get(str(ref))


def test_conditions_use_three_valued_logic():
    unknown_turn = _lookup({"self.speed_kmh": 40})
    assert conditions.evaluate({"eq": ["self.turn", "left"]}, unknown_turn) is None
    assert conditions.evaluate({"all": [{"eq": ["self.turn", "left"]}, {"gt": ["self.speed_kmh", 50]}]}, unknown_turn) is False
    assert conditions.evaluate({"any": [{"eq": ["self.turn", "left"]}, {"gt": ["self.speed_kmh", 30]}]}, unknown_turn) is True
    assert conditions.evaluate({"not": {"eq": ["self.turn", "left"]}}, unknown_turn) is None
    assert conditions.evaluate({"ne": ["self.turn", "left"]}, unknown_turn) is None


def test_comparisons_between_facts_and_type_strictness():
    values = _lookup({"self.on_priority_road": False, "other.on_priority_road": False, "self.breach_count": 1})
    assert conditions.evaluate({"eq": ["self.on_priority_road", {"fact": "other.on_priority_road"}]}, values) is True
    # a flag is never equal to a count, even though Python says True == 1
    assert conditions.evaluate({"eq": ["self.breach_count", True]}, values) is False
    assert conditions.evaluate({"in": ["self.breach_count", [1, 2]]}, values) is True


@pytest.mark.parametrize("tree", [
    "__import__('os').system('true')",
    {"eval": ["self.turn", "x"]},
    {"eq": ["turn", "left"]},
    {"eq": ["self.turn"]},
    {"lt": ["self.speed_kmh", "fast"]},
    {"all": []},
    {"in": ["self.turn", "left"]},
    {"eq": ["self.turn", {"fact": "os.system"}]},
])
def test_malformed_conditions_are_rejected_not_executed(tree):
    with pytest.raises(conditions.ConditionError):
        conditions.check(tree)


def test_rendered_conditions_are_readable():
    text = conditions.render({"all": [{"eq": ["self.turn", "left"]}, {"gt": ["self.speed_kmh", 30]}]})
    assert text == '(self.turn == "left" and self.speed_kmh > 30)'
