"""The C ABI and the C++ header as their users see them: a C program and a C++ program built
with the system's gcc and g++ against include/ and the static library draw every sampler's
samples, which must be Python's `render_samples` bit for bit; bad calls give their status and
message; valgrind finds no leak and no invalid access in the C program."""
import contextlib
import itertools
import pathlib
import shutil
import sys
import subprocess

import numpy as np
import pytest

import samplekit

ROOT = pathlib.Path(__file__).resolve().parents[2]
LIBS = ["-lpthread", "-ldl", "-lm"]


def option_sets(info):
    """Every sampler's defaults, then each value of each of its choice options."""
    sets = [{}]
    for opt in info["options"]:
        if "|" in opt["range"]:
            sets += [{opt["name"]: v} for v in opt["range"].split("|") if v != opt["default"]]
    return sets


CASES = [(s["name"], o) for s in samplekit.samplers() for o in option_sets(s)]


@pytest.fixture(scope="module")
def clients(c_lib, tmp_path_factory):
    """The C and C++ clients, compiled with every warning as an error."""
    out = tmp_path_factory.mktemp("clients")
    c, cpp = out / "samples_c", out / "samples_cpp"
    for compiler, std, src, exe in [("gcc", "-std=c11", "tests/c/samples.c", c),
                                    ("g++", "-std=c++17", "tests/cpp/samples.cpp", cpp)]:
        r = subprocess.run([compiler, std, "-O2", "-Wall", "-Wextra", "-Werror", "-Iinclude", src, c_lib,
                            *LIBS, "-o", str(exe)], cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return c, cpp


def run(exe, *args):
    r = subprocess.run([str(exe), *map(str, args)], capture_output=True)
    assert r.returncode == 0, r.stderr.decode()
    return r.stdout


def test_the_option_sets_cover_every_sampler_and_choice():
    names = {name for name, _ in CASES}
    assert names == {s["name"] for s in samplekit.samplers()}
    assert ("sobol", {"scramble": "owen-exact"}) in CASES and ("halton", {"scramble": "none"}) in CASES
    assert ("stratified", {"jitter": "false"}) in CASES


@pytest.mark.parametrize("name,options", CASES, ids=[f"{n}-{'-'.join(o.values()) or 'default'}" for n, o in CASES])
def test_c_and_cpp_samples_are_pythons_render_samples_bit_for_bit(clients, name, options):
    c, cpp = clients
    w, h, spp, dims, seed = 5, 3, 16, 9, 7
    typed = {k: {"true": True, "false": False}.get(v, v) for k, v in options.items()}
    want = samplekit.render_samples(name, (w, h), spp, dims, seed=seed, **typed)
    opts = [f"{k}={v}" for k, v in options.items()]
    from_c = np.frombuffer(run(c, name, w, h, spp, dims, seed, *opts), dtype=np.float32)
    from_cpp = np.frombuffer(run(cpp, name, w, h, spp, dims, seed, 2, *opts), dtype=np.float32)
    assert from_c.tobytes() == want.tobytes()
    assert from_cpp.tobytes() == want.tobytes()


def test_a_spp_that_is_rounded_and_an_odd_dimension_count_match_python(clients):
    c, _ = clients
    for name, spp, dims in itertools.product(["zsobol", "pmj02bn", "lhs"], [3, 12], [1, 2, 5]):
        with pytest.warns(UserWarning) if name != "lhs" else contextlib.nullcontext():
            want = samplekit.render_samples(name, (3, 2), spp, dims, seed=11)
        got = np.frombuffer(run(c, name, 3, 2, spp, dims, 11), dtype=np.float32)
        assert got.tobytes() == want.tobytes(), (name, spp, dims)


def test_bad_calls_give_their_status_and_message_in_c_and_exceptions_in_cpp(clients):
    for exe in clients:
        assert run(exe, "--errors").decode().strip() == "errors: all as expected"


def test_a_bad_sampler_name_is_one_line_and_exit_2(clients):
    r = subprocess.run([str(clients[0]), "sobel", "2", "2", "4", "2", "0"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == ("unknown sampler 'sobel' (did you mean 'sobol'?); valid: " +
                                ", ".join(s["name"] for s in samplekit.samplers()))


def test_valgrind_finds_no_leak_and_no_invalid_access_in_the_c_client(clients):
    c, _ = clients
    assert shutil.which("valgrind"), "valgrind is missing (scripts/test.sh installs it)"
    # the error cases (every object made and freed, every failure path), then a sampler's
    # cursor and batch calls with options
    for args in (["--errors"], ["sobol", 3, 2, 8, 7, 3, "scramble=owen"]):
        r = subprocess.run(["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite",
                            "--error-exitcode=9", str(c), *map(str, args)], capture_output=True)
        log = r.stderr.decode()
        assert r.returncode == 0, log[-3000:]
        assert "definitely lost: 0 bytes in 0 blocks" in log or "no leaks are possible" in log
        assert "ERROR SUMMARY: 0 errors" in log


def test_a_cpp_path_tracer_on_the_header_converges_at_the_rate_of_samplekits_cornell_box(c_lib, tmp_path):
    """tests/cpp/cornell.cpp is a renderer's own path tracer (triangles, NEE + MIS, depth 5)
    drawing its dimensions through samplekit.hpp: its error against the shipped reference falls
    with spp at the rate of samplekit's own `cornell` render, and is about the same."""
    exe = tmp_path / "cornell"
    r = subprocess.run(["g++", "-std=c++17", "-O2", "-Wall", "-Wextra", "-Werror", "-Iinclude", "tests/cpp/cornell.cpp",
                        c_lib, *LIBS, "-o", str(exe)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    spps = [4, 16, 64]
    reference = samplekit.reference("cornell", (64, 64), filter="box")
    for sampler in ["zsobol", "independent"]:
        lines = run(exe, sampler, 7, 2, *spps).decode().split()
        cpp = np.array([float(v) for v in lines[1::2]])
        assert [int(v) for v in lines[0::2]] == spps
        ours = np.array([np.sqrt(((samplekit.render("cornell", sampler=sampler, spp=s, size=(64, 64), filter="box",
                                                     seed=7) - reference) ** 2).mean()) for s in spps])
        slope_cpp, slope_ours = (np.polyfit(np.log(spps), np.log(e), 1)[0] for e in (cpp, ours))
        # falling (independent: -0.41 here, the Monte Carlo -0.5 but for the light's fireflies
        # at 4 spp), at the same rate and error within a few percent
        assert slope_cpp < -0.35 and slope_ours < -0.35, (sampler, cpp, ours)
        assert abs(slope_cpp - slope_ours) < 0.1, (sampler, slope_cpp, slope_ours)
        assert np.all(np.abs(cpp / ours - 1) < 0.15), (sampler, cpp, ours)


def test_find_package_samplekit_builds_a_cpp_project_after_the_install_step(tmp_path):
    """scripts/install-c.sh PREFIX, then a CMake project with find_package(samplekit): its
    program draws Python's values."""
    cmake = shutil.which("cmake", path=str(pathlib.Path(sys.executable).parent)) or shutil.which("cmake")
    assert cmake, "cmake is missing (scripts/test.sh installs it into the venv)"
    prefix, build = tmp_path / "prefix", tmp_path / "build"
    r = subprocess.run(["scripts/install-c.sh", "--profile", "quick", str(prefix)], cwd=ROOT, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (prefix / "lib" / "cmake" / "samplekit").iterdir()) == [
        "samplekitConfig.cmake", "samplekitConfigVersion.cmake"]
    for args in ([cmake, "-S", str(ROOT / "tests" / "cmake"), "-B", str(build), f"-DCMAKE_PREFIX_PATH={prefix}"],
                 [cmake, "--build", str(build)]):
        r = subprocess.run(args, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
    out = run(build / "consumer").decode().split()
    want = samplekit.render_samples("sobol", (4, 4), 16, 4, seed=1)[2, 1, 3]
    assert [np.float32(v) for v in out[:2]] == [want[2], want[3]] and out[2] == "16"
