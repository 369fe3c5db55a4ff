"""learn (waiting with progress, or not), job, cancel, wait, models, model, delete_model."""

from __future__ import annotations

import threading
import time

import pytest

import sightline
from conftest import Server


@pytest.fixture(scope="module")
def uploaded(client: sightline.Client, examples) -> sightline.Client:
    client.upload(examples / "breakfast.json")
    return client


def test_learn_follows_the_job_and_returns_the_model(uploaded: sightline.Client):
    seen: list[sightline.Job] = []
    model = uploaded.learn("coffee_corner", topology="star", on_progress=seen.append)
    assert seen and seen[-1].state == "succeeded" and seen[-1].model_version == model.version
    assert all(job.id == seen[0].id for job in seen)
    assert model.name == "coffee_corner" and model.version >= 1
    assert model.summary.strategy == "star" and model.summary.optimizer is None
    assert model.summary.false_positive_rate is None  # -1: not measured for star
    assert (model.summary.snapshot_count, model.summary.object_count) == (60, 4)
    assert {str(o) for o in model.objects} == {"CoffeeMachine#1", "Cup#2", "SugarBowl#1",
                                               "MilkJug#1"}
    assert len(model.topology) == 3 and model.job_id == seen[0].id
    assert model.proto.name == "coffee_corner"


def test_a_declared_detector_noise_is_stored_with_the_model(uploaded: sightline.Client):
    model = uploaded.learn("coffee_corner", topology="star", angle_noise=0.0)
    noise = model.proto.parameters.detector_noise
    assert noise.HasField("angle_deg") and noise.angle_deg == 0.0  # 0 is a value
    assert noise.HasField("position_m")  # the server's default, stored with the model
    assert model.proto.parameters.bin_size == 0  # derived tolerances


def test_optimized_learning_reports_measured_rates(uploaded: sightline.Client):
    model = uploaded.learn("coffee_corner", optimizer="annealing", time_budget=5, seed=3,
                           max_evaluations=20)
    assert model.summary.strategy == "optimized" and model.summary.optimizer == "annealing"
    assert model.summary.false_positive_rate is not None
    assert 0 <= model.summary.false_positive_rate <= 1
    assert model.summary.evaluations <= 20


def test_learn_without_waiting_returns_the_job(uploaded: sightline.Client):
    job = uploaded.learn("breakfast_setting", topology="Plate#1:Cup#1,Plate#1:Knife#1,"
                         "Plate#1:Fork#1,Plate#1:Spoon#1,Plate#1:Placemat#1", wait=False)
    assert job.id.startswith("job-") and job.category == "breakfast_setting"
    assert job.state in ("queued", "running", "succeeded")
    model = uploaded.wait(job)
    assert uploaded.job(job.id).state == "succeeded"
    assert model.summary.strategy == "explicit"
    assert {frozenset((str(a), str(b))) for a, b in model.topology} == {
        frozenset(("Plate#1", other)) for other in
        ("Cup#1", "Knife#1", "Fork#1", "Spoon#1", "Placemat#1")}


def test_cancel_ends_a_job_and_the_next_one_runs(uploaded: sightline.Client):
    job = uploaded.learn("coffee_corner", time_budget=600, max_evaluations=100000, wait=False)
    cancelled = uploaded.cancel(job)
    assert cancelled.id == job.id and cancelled.state == "cancelled"
    with pytest.raises(sightline.JobFailed) as failed:
        uploaded.wait(job.id)
    assert failed.value.job.state == "cancelled"
    assert uploaded.job(job.id).state == "cancelled"
    assert uploaded.learn("coffee_corner", topology="star").summary.strategy == "star"


def test_wait_watches_again_when_the_server_ends_an_idle_watch(tmp_path, examples):
    server = Server(tmp_path, "--watch-idle-seconds", "1")
    try:
        with server.client() as client:
            client.upload(examples / "breakfast.json")
            # The long job holds the only learning worker; the second waits
            # in the queue, unchanged, so the server ends its watch each second.
            long = client.learn("coffee_corner", time_budget=600, max_evaluations=100000,
                                wait=False)
            queued = client.learn("breakfast_setting", topology="star", wait=False)
            timer = threading.Timer(2.5, client.cancel, args=(long,))
            timer.start()
            started = time.monotonic()
            model = client.wait(queued)
            timer.join()
            assert model.name == "breakfast_setting"
            assert time.monotonic() - started >= 2.5, "it waited for the long job to go"
    finally:
        server.stop()


def test_models_model_and_delete_model(uploaded: sightline.Client):
    first = uploaded.learn("breakfast_setting", topology="complete")
    second = uploaded.learn("breakfast_setting", topology="star")
    assert second.version == first.version + 1
    newest = {m.name: m.version for m in uploaded.models()}
    assert newest["breakfast_setting"] == second.version
    versions = [m.version for m in uploaded.models("breakfast_setting")]
    assert first.version in versions and second.version in versions
    assert uploaded.model("breakfast_setting").version == second.version
    assert uploaded.model("breakfast_setting", version=first.version).summary.strategy == \
        "complete"
    assert uploaded.delete_model("breakfast_setting", version=second.version) == 1
    assert uploaded.model("breakfast_setting").version == first.version


def test_selection_options_need_the_optimized_topology(uploaded: sightline.Client):
    with pytest.raises(sightline.InputError, match="seed: only for topology"):
        uploaded.learn("coffee_corner", topology="star", seed=3)
    with pytest.raises(sightline.InputError, match="optimizer: genetic not in"):
        uploaded.learn("coffee_corner", optimizer="genetic")
