"""client.search(): a session's next views, reports, state and end."""

from __future__ import annotations

import json

import pytest

import sightline


def test_a_session_finds_what_it_is_told(learned: sightline.Client, examples):
    world = json.loads((examples / "worlds/breakfast_kitchen.json").read_text())["objects"]
    breakfast = [o for o in world if o["type"] in ("Placemat", "Plate", "Cup", "Knife", "Fork",
                                                    "Spoon")]
    with learned.search(environment="kitchen", robot=(3.45, 0.45, 90),
                        categories=["breakfast_setting"], camera={"fovXDeg": 40, "far": 1.8},
                        search_demonstrated_places=True) as search:
        assert search.id and search.categories == ("breakfast_setting",)
        assert search.state() == "active" and not search.complete
        view = search.next_view()
        assert view.found and view.demonstrated and view.object_types
        partial = search.report(breakfast[:4])
        assert partial.new_objects == 4 and not partial.complete
        assert {o.type for o in partial.found_objects} == {"Placemat", "Plate", "Cup", "Knife"}
        assert partial.instances[0].category == "breakfast_setting"
        assert search.next_view(robot=view.robot).found  # now from predictions
        done = search.report(breakfast[4:])
        assert done.complete and search.complete and done.instances[0].confidence == 1.0
        assert search.state() == "complete"
        with pytest.raises(sightline.FailedPrecondition, match="session_id"):
            search.report(breakfast[:1])
    assert search.state() == "complete"  # ending a complete session keeps its state


def test_leaving_the_block_ends_the_session(learned: sightline.Client):
    with learned.search(environment="kitchen", robot=sightline.RobotState(3.45, 0.45, 90)) as s:
        assert set(s.categories) == {m.name for m in learned.models()}  # default: every model
        # Nothing found yet, so nothing predicted: the direct search plans.
        view = s.next_view()
        assert view.found and view.direct and not view.demonstrated
        assert 0 < view.direct_places and view.direct_places_seen == 0
    assert s.state() == "ended"
    with pytest.raises(sightline.FailedPrecondition):
        s.next_view()
