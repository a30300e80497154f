"""axisbench.numerics: training gives the same weights whichever instruction set the environment
asks torch's kernels for, because the package pins them to AVX2 before torch loads.

The two trainings run as subprocesses of scripts/train_bc.py on a small demonstration file made
here with h5py, one with the environment asking for the widest ISA (ATEN_CPU_CAPABILITY=avx512,
ONEDNN_MAX_CPU_ISA=ALL, OPENBLAS_CORETYPE unset) and one for AVX2, and their tensors are compared
exactly. Without the pin (AXISBENCH_NATIVE_CPU=1) the same two trainings differ on an AVX-512
machine: the second test shows that there, so the first is not vacuous. On a CPU without
AVX-512 both ISAs are the same code path and that test is skipped."""

import json
import os
import subprocess

import h5py
import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="python3-torch is not installed")

from conftest import BINARY, PYTHON, ROOT, SCRIPTS  # noqa: E402

DEMOS, STEPS, SIZE = 4, 24, 24  # a tiny dataset: 96 samples of 24 x 24 px
WIDEST = {"ATEN_CPU_CAPABILITY": "avx512", "ONEDNN_MAX_CPU_ISA": "ALL", "DNNL_MAX_CPU_ISA": "ALL"}
AVX2 = {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "AVX2", "DNNL_MAX_CPU_ISA": "AVX2"}
ISA_KEYS = set(WIDEST) | {"OPENBLAS_CORETYPE", "MKL_ENABLE_INSTRUCTIONS", "MKL_CBWR",
                          "AXISBENCH_NATIVE_CPU"}


def has_avx512():
    with open("/proc/cpuinfo") as f:
        return any(line.startswith("flags") and " avx512f" in line for line in f)


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    """Smooth random images and actions in the layout train_bc reads (inspect_demos' keys)."""
    path = tmp_path_factory.mktemp("numerics") / "demos.hdf5"
    rng = np.random.default_rng(7)
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for d in range(DEMOS):
            g = data.create_group(f"demo_{d}")
            obs = g.create_group("obs")
            for key in ("agentview_rgb", "eye_in_hand_rgb"):
                obs[key] = rng.integers(0, 256, (STEPS, SIZE, SIZE, 3), dtype=np.uint8)
            obs["ee_pos"] = rng.normal(0.3, 0.1, (STEPS, 3))
            obs["ee_ori"] = rng.normal(0.0, 1.0, (STEPS, 3))
            obs["gripper_states"] = rng.uniform(0.0, 0.05, (STEPS, 2))
            g["actions"] = rng.normal(0.0, 0.01, (STEPS, 7)).astype(np.float32)
    return path


def train(demos, out, isa_env):
    env = {k: v for k, v in os.environ.items() if k not in ISA_KEYS}
    env.update(isa_env)
    proc = subprocess.run([PYTHON, str(SCRIPTS / "train_bc.py"), str(demos), "--out", str(out),
                           "--image-size", str(SIZE), "--epochs", "2", "--batch-size", "16",
                           "--seed", "3", "--threads", "1"],
                          capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return torch.load(str(out), map_location="cpu")


def weights_differing(a, b):
    """Names of the state-dict tensors that are not equal bit for bit."""
    assert a.keys() == b.keys()
    return [k for k in a if not torch.equal(a[k], b[k])]


def test_pinned_training_gives_the_same_weights_whichever_isa_the_environment_asks(demos, tmp_path):
    wide = train(demos, tmp_path / "wide.pt", WIDEST)
    avx2 = train(demos, tmp_path / "avx2.pt", AVX2)
    assert weights_differing(wide["state_dict"], avx2["state_dict"]) == []
    assert wide["train"]["final_loss"] == avx2["train"]["final_loss"]
    for ckpt in (wide, avx2):
        facts = ckpt["train"]["numerics"]
        assert facts["kernel_isa"] == "avx2 (pinned)"
        assert facts["pinned_env"]["ATEN_CPU_CAPABILITY"] == "avx2"
        assert facts["torch_cpu_capability"] == "AVX2"
        assert facts["cpu_model"] and facts["torch"] == torch.__version__


@pytest.mark.skipif(not has_avx512(), reason="this CPU has no AVX-512: both ISAs are one path")
def test_without_the_pin_the_isa_changes_the_weights_on_an_avx512_machine(demos, tmp_path):
    native = {"AXISBENCH_NATIVE_CPU": "1"}
    wide = train(demos, tmp_path / "wide.pt", {**WIDEST, **native})
    avx2 = train(demos, tmp_path / "avx2.pt", {**AVX2, **native})
    assert wide["train"]["numerics"]["kernel_isa"] == "native"
    assert wide["train"]["numerics"]["torch_cpu_capability"] == "AVX512"
    assert weights_differing(wide["state_dict"], avx2["state_dict"]) != []


def test_pin_refuses_once_torch_is_loaded():
    code = ("import torch\nfrom axisbench import numerics\n"
            "try:\n    numerics.pin()\nexcept RuntimeError as e:\n    print('refused:', e)\n")
    env = {k: v for k, v in os.environ.items() if k not in ISA_KEYS}  # this process pinned
    env["PYTHONPATH"] = str(SCRIPTS.parent / "python")
    out = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "refused: axisbench.numerics.pin() must run before torch is imported" in out.stdout


# ---- rendering: Mesa llvmpipe's code generation (render/egl_context.hpp) ----

WIDTHS = ("128", "256", "512")  # LP_NATIVE_VECTOR_WIDTH values llvmpipe honours, bits


def render_env(extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("LP_NATIVE_VECTOR_WIDTH", "AXISBENCH_NATIVE_CPU")}
    return {**env, "AXISBENCH_ROOT": str(ROOT), **extra}


def renderer_string(extra):
    proc = subprocess.run([str(BINARY), "bench", "render", "--json", "--observations", "1",
                           "--repeats", "1", "--size", "64"],
                          capture_output=True, text=True, env=render_env(extra), timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)["settings"]["device"]


@pytest.mark.skipif(not BINARY.exists(), reason="axisbench is not built")
def test_the_harness_pins_llvmpipe_to_256_bit_vectors_unless_asked_not_to():
    description = renderer_string({"LP_NATIVE_VECTOR_WIDTH": "512"})
    if "llvmpipe" not in description:
        pytest.skip(f"not rendering with llvmpipe: {description}")
    assert "256 bits" in description
    assert "512 bits" in renderer_string({"LP_NATIVE_VECTOR_WIDTH": "512",
                                          "AXISBENCH_NATIVE_CPU": "1"})


@pytest.mark.skipif(not BINARY.exists(), reason="axisbench is not built")
def test_rendered_views_depth_segmentation_and_cues_do_not_depend_on_the_vector_width(tmp_path):
    """What the pin guards against, measured: this scene's images are byte-identical at every
    width llvmpipe offers on this machine (so a render fingerprint from a machine whose Mesa
    picks another width still holds); the pin keeps it so whatever a future Mesa changes."""
    outputs = {}
    for width in WIDTHS:
        out = tmp_path / width
        proc = subprocess.run([str(BINARY), "render", "--task", str(ROOT / "tasks/pick_up_bowl.json"),
                               "--out", str(out), "--expert-steps", "12", "--depth",
                               "--segmentation", "--cues", "axis_cue,reticle,trace,plucker"],
                              capture_output=True, text=True, timeout=300,
                              env=render_env({"LP_NATIVE_VECTOR_WIDTH": width,
                                              "AXISBENCH_NATIVE_CPU": "1"}))
        assert proc.returncode == 0, proc.stderr
        outputs[width] = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
    assert len(outputs["256"]) >= 8  # views, depth, segmentation and cues of both views
    for width in WIDTHS:
        assert outputs[width].keys() == outputs["256"].keys()
        differing = [n for n in outputs[width] if outputs[width][n] != outputs["256"][n]]
        assert differing == [], f"LP_NATIVE_VECTOR_WIDTH={width}: {differing} differ from 256"
