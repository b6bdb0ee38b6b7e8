"""The Python module against the command line on the bundled examples: the same library bytes,
the same records field for field, the same simulated readings, scores and hypotheses, and the
command line's one-line error messages as cfid.Error.

Run by ctest (PythonModule), which sets PYTHONPATH to the built module and CFID_BINARY,
CFID_SOURCE_DIR and CFID_TEST_TMPDIR.
"""

import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import cfid

BINARY = os.environ["CFID_BINARY"]
SOURCE = pathlib.Path(os.environ["CFID_SOURCE_DIR"])
PAPER = SOURCE / "examples" / "paper"
PLATE_SENSOR = SOURCE / "examples" / "evaluation" / "plate" / "sensor-uniform.json"
PEG = SOURCE / "examples" / "evaluation" / "peg-in-hole"
VERTEX_FACE = np.array([0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301])


@pytest.fixture(scope="module")
def work():
    path = pathlib.Path(os.environ["CFID_TEST_TMPDIR"])
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True)
    return path


def run(*args, check=True):
    result = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check:
        assert result.returncode == 0, result.stderr
    return result


def json_lines(text):
    return [json.loads(line) for line in text.splitlines()]


def read_readings(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[c]) for c in ("fx", "fy", "fz", "mx", "my", "mz")] for r in rows])


@pytest.fixture(scope="module")
def paper_library(work):
    path = work / "paper.cfidlib"
    run("compile", PAPER / "hypotheses.json", "-o", path)
    return path


@pytest.fixture(scope="module")
def plate_readings(work):
    folder = work / "plate"
    run("simulate", PAPER / "hypotheses.json", "--sensor", PLATE_SENSOR, "--trials", 60, "--seed", 4, "-o", folder)
    return folder


def test_compile_writes_the_command_lines_library(work, paper_library):
    library = cfid.compile_library(cfid.load_hypotheses(str(PAPER / "hypotheses.json")))
    assert library.names[0] == "face-face" and len(library) == 9
    library.save(str(work / "python.cfidlib"))
    assert (work / "python.cfidlib").read_bytes() == paper_library.read_bytes()
    loaded = cfid.Library.load(str(paper_library))
    assert loaded.names == library.names
    assert loaded.dimensions == [6, 5, 5, 5, 5, 3, 3, 3, 3]


@pytest.mark.parametrize("method", ["specific", "paper"])
def test_identify_gives_the_command_lines_records(paper_library, plate_readings, method):
    readings_csv = plate_readings / "readings.csv"
    expected = json_lines(run("identify", paper_library, "--sensor", PLATE_SENSOR, "--input", readings_csv,
                              "--method", method).stdout)
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)),
                                 method=method)
    records = identifier.identify(read_readings(readings_csv))
    assert records == expected
    assert len(records) == 60


def test_identify_takes_one_reading_and_top(paper_library):
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)),
                                 cfid.load_sensor(str(PAPER / "sensor-vertex-face.json")))
    expected = json_lines(run("identify", paper_library, "--sensor", PAPER / "sensor-vertex-face.json", "--wrench",
                              ",".join(map(str, VERTEX_FACE)), "--top", 3).stdout)
    (record,) = identifier.identify(VERTEX_FACE, top=3)
    assert [record] == expected
    assert record["case"] == "several" and record["best"] == "vertex-face-x+y-"
    assert len(record["hypotheses"]) == 3


def test_confidences_are_the_records_in_name_order(paper_library, plate_readings):
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)))
    readings = read_readings(plate_readings / "readings.csv")[:10]
    confidences = identifier.confidences(readings)
    assert confidences.shape == (10, 9)
    column = {name: k for k, name in enumerate(identifier.names)}
    for row, record in zip(confidences, identifier.identify(readings)):
        for h in record["hypotheses"]:
            assert row[column[h["name"]]] == h["confidence"]
        assert abs(row.sum() - 1) < 1e-12


def test_tracker_gives_the_command_lines_tracked_records(paper_library, plate_readings):
    readings_csv = plate_readings / "readings.csv"
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)))
    for lag, window in ((0, 1), (5, 1), (3, 10)):
        expected = json_lines(run("identify", paper_library, "--sensor", PLATE_SENSOR, "--input", readings_csv,
                                  "--track", "--lag", lag, "--window", window).stdout)
        assert cfid.Tracker(identifier, lag=lag, window=window).track(read_readings(readings_csv)) == expected
        # One reading at a time gives the same records.
        tracker = cfid.Tracker(identifier, lag=lag, window=window)
        one_by_one = [r for r in map(tracker.update, read_readings(readings_csv)) if r is not None]
        while (r := tracker.flush()) is not None:
            one_by_one.append(r)
        assert one_by_one == expected
        assert abs(tracker.filtered.sum() - 1) < 1e-12


def test_an_unranked_tracker_gives_the_ranked_records_values(paper_library, plate_readings):
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)))
    readings = read_readings(plate_readings / "readings.csv")[:200]
    column = {name: k for k, name in enumerate(identifier.names)}
    for lag in (0, 3):
        ranked = cfid.Tracker(identifier, lag=lag).track(readings)
        unranked = cfid.Tracker(identifier, lag=lag, rank=False).track(readings)
        assert len(unranked) == len(ranked) == len(readings)
        for record, answer in zip(ranked, unranked):
            assert set(answer) == {"index", "case", "best", "confidence", "single_case", "single_best",
                                   "single_confidence"}
            for field in ("index", "case", "best", "single_case", "single_best", "single_confidence"):
                assert answer[field] == record[field], field
            assert answer["confidence"].shape == (len(identifier.names),)
            for h in record["hypotheses"]:
                assert answer["confidence"][column[h["name"]]] == h["confidence"]
        # One reading at a time: None while the lag fills, then the same answers.
        tracker = cfid.Tracker(identifier, lag=lag, rank=False)
        one_by_one = [a for a in map(tracker.update, readings) if a is not None]
        while (a := tracker.flush()) is not None:
            one_by_one.append(a)
        assert [a["index"] for a in one_by_one] == list(range(len(readings)))
        assert all((a["confidence"] == b["confidence"]).all() and a["best"] == b["best"]
                   for a, b in zip(one_by_one, unranked))


def test_a_tracker_refuses_a_second_thread(paper_library):
    # A Tracker is one stream's state: while one thread tracks a batch (the GIL released), a call
    # from another thread is refused with cfid.Error instead of racing on it.
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)))
    tracker = cfid.Tracker(identifier)
    worker = threading.Thread(target=tracker.track, args=(np.tile(VERTEX_FACE / 10, (20000, 1)),))
    worker.start()
    refused = 0
    while worker.is_alive():
        try:
            tracker.filtered
        except cfid.Error as error:
            assert "in use by another thread" in str(error)
            refused += 1
        time.sleep(0.001)
    worker.join()
    assert refused > 0
    assert abs(tracker.filtered.sum() - 1) < 1e-12  # free again


def test_simulate_draws_the_command_lines_readings(work):
    hypotheses = cfid.load_hypotheses(str(PAPER / "hypotheses.json"))
    folder = work / "simulated"
    run("simulate", PAPER / "hypotheses.json", "--sensor", PLATE_SENSOR, "--trials", 25, "--seed", 9, "-o", folder)
    simulated = cfid.simulate(hypotheses, cfid.load_sensor(str(PLATE_SENSOR)), trials=25, seed=9)
    np.testing.assert_array_equal(simulated["readings"], read_readings(folder / "readings.csv"))
    np.testing.assert_array_equal(simulated["noise_free"], read_readings(folder / "truth.csv"))
    with open(folder / "truth.csv", newline="") as f:
        names = [r["name"] for r in csv.DictReader(f)]
    assert [hypotheses[k].name for k in simulated["formation"]] == names


def test_evaluate_scores_as_the_command_line(paper_library, plate_readings):
    expected = json.loads(run("evaluate", paper_library, "--sensor", PLATE_SENSOR, "--input",
                              plate_readings / "readings.csv", "--truth", plate_readings / "truth.csv",
                              "--json").stdout)
    with open(plate_readings / "truth.csv", newline="") as f:
        truth = [r["name"] for r in csv.DictReader(f)]
    scores = cfid.evaluate(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)),
                           read_readings(plate_readings / "readings.csv"), truth,
                           noise_free=read_readings(plate_readings / "truth.csv"))
    assert scores["names"] == expected["names"]
    assert scores["confusion"] == expected["confusion"]
    assert scores["pose"]["all"]["accuracy"] == expected["accuracy"]
    assert scores["pose"]["unambiguous"]["readings"] == expected["readings"] - expected["ambiguous"]


def test_hypothesize_finds_the_command_lines_formations(work):
    scene = SOURCE / "examples" / "scenes" / "peg-in-hole.json"
    run("hypothesize", scene, "-o", work / "peg.json")
    written = json.loads((work / "peg.json").read_text())["hypotheses"]
    formations = cfid.hypothesize(str(scene))
    assert [f.name for f in formations] == [h["name"] for h in written]
    assert [f.label for f in formations] == [h["label"] for h in written]
    assert formations[0].label == "floor(4) + wall_xm(4) + wall_ym(4) @o0"
    assert len(formations) == 61
    assert all(len(f.contacts) > 0 for f in formations)
    assert len(cfid.hypothesize(str(scene), resolution=1)) < 61


def test_errors_are_the_command_lines_lines(work, paper_library):
    missing = work / "missing.json"
    line = run("compile", missing, "-o", work / "x.cfidlib", check=False).stderr.strip()
    assert line.startswith("cfid: error: ")
    with pytest.raises(cfid.Error) as error:
        cfid.load_hypotheses(str(missing))
    assert str(error.value) == line[len("cfid: error: "):]

    bad = work / "bad-sensor.json"
    bad.write_text('{"format": "cfid-sensor/1", "rotation": [[1,0,0],[0,1,0],[0,0,1]], '
                   '"translation": [0,0,0], "bounds": [1,1,1,1,1,-1]}')
    line = run("identify", paper_library, "--sensor", bad, "--wrench", "0,0,1,0,0,0", check=False).stderr.strip()
    with pytest.raises(cfid.Error) as error:
        cfid.load_sensor(str(bad))
    assert "cfid: error: " + str(error.value) == line

    corrupt = work / "corrupt.cfidlib"
    data = bytearray(paper_library.read_bytes())
    data[100] ^= 0xFF
    corrupt.write_bytes(bytes(data))
    line = run("inspect", corrupt, check=False).stderr.strip()
    with pytest.raises(cfid.Error) as error:
        cfid.Library.load(str(corrupt))
    assert "cfid: error: " + str(error.value) == line


def test_bad_arguments_raise_cfid_error(paper_library):
    library = cfid.Library.load(str(paper_library))
    sensor = cfid.load_sensor(str(PLATE_SENSOR))
    identifier = cfid.Identifier(library, sensor)
    with pytest.raises(cfid.Error, match="shape"):
        identifier.identify(np.zeros((3, 5)))
    with pytest.raises(cfid.Error, match="reading 1: reading component mz is not finite"):
        identifier.identify(np.array([[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, 0, np.nan]]))
    with pytest.raises(cfid.Error, match="unknown identification method"):
        cfid.Identifier(library, sensor, method="guess")
    with pytest.raises(cfid.Error, match="arithmetic"):
        cfid.compile_library(library.hypotheses, arithmetic="decimal")
    with pytest.raises(cfid.Error):
        cfid.Tracker(identifier, switch_rate=2)
    with pytest.raises(cfid.Error, match="window must be a whole number of readings"):
        cfid.Tracker(identifier, window=0)
    # fz at 0.9e12 half widths: the identifier takes it alone, a window of 5 readings not.
    large = np.array([[0, 0, -1, 0, 0, 0], [0, 0, -0.9e12 * sensor.half_widths[2], 0, 0, 0]])
    cfid.Tracker(identifier).track(large)
    with pytest.raises(cfid.Error, match="reading 1: reading component fz is out of range for a window of 5"):
        cfid.Tracker(identifier, window=5).track(large)
    with pytest.raises(cfid.Error, match="resolution"):
        cfid.hypothesize(str(SOURCE / "examples" / "scenes" / "peg-in-hole.json"), resolution=2)


def counting_share(work):
    """How fast a Python thread counts while `work()` runs, as a share of how fast it counts while
    the main thread sleeps, and how long `work()` took."""
    done = threading.Event()
    ticks = 0

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1

    counter = threading.Thread(target=count)
    counter.start()
    start, before = time.monotonic(), ticks
    time.sleep(0.2)
    rate = (ticks - before) / (time.monotonic() - start)
    start, before = time.monotonic(), ticks
    work()
    seconds, during = time.monotonic() - start, ticks - before
    done.set()
    counter.join()
    return during / (rate * seconds), seconds


def test_batches_let_other_python_threads_run(paper_library):
    # The GIL is released while a batch is identified: another Python thread keeps running
    # meanwhile (at 0.8-1.1 of the rate it has while the main thread sleeps, on an idle machine;
    # 0.4 with builds on both cores). With the GIL held it would stop for the whole batch
    # (measured: about 0). The batch repeats until it has lasted half a second, so that a few
    # switch intervals of 5 ms cannot pass for the thread running.
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(PLATE_SENSOR)))
    readings = np.tile(VERTEX_FACE / 10, (1000, 1))

    def work():
        start = time.monotonic()
        while time.monotonic() - start < 0.5:
            identifier.confidences(readings)

    share, _ = counting_share(work)
    assert share > 0.1


def test_the_example_script_writes_both_plots(work):
    out = work / "plots"
    script = SOURCE / "python" / "examples" / "plot_evaluation.py"
    result = subprocess.run([sys.executable, str(script), str(PAPER / "hypotheses.json"), str(PLATE_SENSOR), str(out),
                             "--trials", "200"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "200 readings: accuracy" in result.stdout
    for name in ("confusion.png", "reliability.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_ceiling_script_identifies_the_dwell_means(work, paper_library):
    folder = work / "trajectory"
    run("simulate", PAPER / "hypotheses.json", "--sensor", PLATE_SENSOR, "--trajectory", "--trials", 400,
        "--dwell", 100, "--seed", 3, "-o", folder)
    script = SOURCE / "scripts" / "track-ceiling.py"
    result = subprocess.run([sys.executable, str(script), str(paper_library), str(PLATE_SENSOR), str(folder),
                             "--caps", "1,0"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    rows = [line.split("|")[1:-1] for line in result.stdout.splitlines()[2:]]
    assert [r[0].strip() for r in rows] == ["1", "whole dwell"]

    # The uniform sensor as Gaussian of the same covariance; each dwell's running mean by a loop.
    with open(PLATE_SENSOR) as f:
        sensor = json.load(f)
    sensor["sigma"] = [b / np.sqrt(3) for b in sensor["bounds"]]
    with open(work / "gaussian.json", "w") as f:
        json.dump(sensor, f)
    identifier = cfid.Identifier(cfid.Library.load(str(paper_library)), cfid.load_sensor(str(work / "gaussian.json")))
    readings = read_readings(folder / "readings.csv")
    with open(folder / "truth.csv", newline="") as f:
        truth = [r["name"] for r in csv.DictReader(f)]
    scaled, total, count = [], np.zeros(6), 0
    for t, name in enumerate(truth):
        if t > 0 and name != truth[t - 1]:
            total, count = np.zeros(6), 0
        total, count = total + readings[t], count + 1
        scaled.append(total / np.sqrt(count))
    assert len(set(truth)) > 1  # the sequence switches, so the means restart
    for row, inputs in zip(rows, (readings, np.array(scaled))):
        best = np.argmax(np.nan_to_num(identifier.confidences(inputs), nan=0.0), axis=1)
        accuracy = np.mean([identifier.names[b] == name for b, name in zip(best, truth)])
        assert float(row[2]) == pytest.approx(accuracy, abs=5e-5)

    bad = subprocess.run([sys.executable, str(script), str(paper_library), str(PLATE_SENSOR), str(folder),
                          "--caps", "1,x"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.startswith("track-ceiling.py: error: --caps")
    missing = subprocess.run([sys.executable, str(script), str(paper_library), str(PLATE_SENSOR), str(work / "none")],
                             capture_output=True, text=True)
    assert missing.returncode == 2 and len(missing.stderr.splitlines()) == 1
