"""Buildings from the command line: generation, statistics, the map format and its errors."""

from __future__ import annotations

import json

import pytest

from beaconswarm import core


def test_generate_is_deterministic_per_seed(cli):
    a = cli("env", "generate", "mixed", "--seed", "5", check=True).stdout
    b = cli("env", "generate", "mixed", "--seed", "5", check=True).stdout
    c = cli("env", "generate", "mixed", "--seed", "6", check=True).stdout
    assert a == b
    assert a != c


@pytest.mark.parametrize("kind", ["corridor", "open", "mixed"])
def test_generated_maps_round_trip(kind, tmp_path):
    for seed in range(20):
        text = core.generate_map(kind, seed)
        assert core.parse_map(text) == text
        path = tmp_path / "m.txt"
        path.write_text(text)
        assert core.load_map(path) == text


def test_generate_writes_map_and_png(cli, tmp_path):
    out, png = tmp_path / "m.txt", tmp_path / "m.png"
    cli(
        "env",
        "generate",
        "corridor",
        "--complexity",
        "high",
        "-o",
        str(out),
        "--png",
        str(png),
        check=True,
    )
    assert core.parse_map(out.read_text()) == out.read_text()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("level,mean", [("low", 3.56), ("medium", 5.82), ("high", 9.5)])
def test_corridor_stats_match_the_paper(cli, level, mean):
    out = cli(
        "env", "stats", "corridor", "--complexity", level, "--samples", "1000", "--json", check=True
    ).stdout
    stats = json.loads(out)
    assert stats["samples"] == 1000
    assert stats["cells_mean"] == 40
    assert abs(stats["branches_mean"] - mean) / mean < 0.05


@pytest.mark.parametrize("level,n", [("low", 5), ("medium", 7), ("high", 10)])
def test_open_stats(cli, level, n):
    stats = json.loads(
        cli(
            "env", "stats", "open", "--obstacles", level, "--samples", "300", "--json", check=True
        ).stdout
    )
    assert stats["obstacles_mean"] == n


def test_mixed_stats(cli):
    stats = json.loads(
        cli("env", "stats", "mixed", "--samples", "300", "--json", check=True).stdout
    )
    assert stats["rooms_mean"] == 2
    assert stats["corridor_cells_mean"] == 22


def test_large_building(cli):
    stats = json.loads(
        cli(
            "env", "stats", "corridor", "--cells", "10000", "--samples", "2", "--json", check=True
        ).stdout
    )
    assert stats["cells_mean"] == 10000


BAD_MAPS = [
    ("###\n#Bx\n###\n", "2:3: unknown character 'x'"),
    ("#B#\n#B#\n", "2:2: a second base cell 'B'"),
    ("###\n#.#\n###\n", "no base cell 'B'"),
    ("; nothing\n", "1:1: the map is empty"),
    ("#####\n#B#.#\n#####\n", "2:4: free cell not reachable"),
    ("##\t#\n#B.#\n", "1:3: tab character"),
]


@pytest.mark.parametrize("text,message", BAD_MAPS)
def test_bad_map_files_get_one_line_errors(cli, tmp_path, text, message):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    proc = cli("run", "--map", str(path))
    assert proc.returncode == 2
    assert f"{path}:" in proc.stderr
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_missing_and_binary_map_files(cli, tmp_path):
    proc = cli("run", "--map", str(tmp_path / "nope.txt"))
    assert proc.returncode == 2 and "no such map file" in proc.stderr
    binary = tmp_path / "bin.txt"
    binary.write_bytes(b"\xff\xfe\x00")
    proc = cli("run", "--map", str(binary))
    assert proc.returncode == 2 and "not a UTF-8 text file" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_one_name_for_corridor_cells_in_the_cli_and_in_python(cli):
    from beaconswarm import core

    for kind, floor in (("corridor", 30), ("mixed", 30 + 2 * 3 * 3)):  # two 3 x 3 rooms
        text = core.generate_map(kind, 4, corridor_cells=30)
        assert cli("env", "generate", kind, "--seed", "4", "--corridor-cells", "30",
                   check=True).stdout == text
        assert text.count(".") + text.count("B") == floor
