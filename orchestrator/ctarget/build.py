"""`orchestrator build --target c`: C co-simulation FMUs of the registry's blocks (FMI 2.0).

Each block's C FMU is made of the same description as its Python FMU: the model description comes from the
Python FMU built from the same slave (the same variables, units, ranges and annotations), the model is the
block's C model file in blocks/c (a short law, written beside its Python with a test that both agree) or C
generated from the same data as its Python (a chain's derived equations), and every C FMU shares one FMI layer
(blocks/c/wec_fmi2.c) over the standard FMI headers that fmpy ships. The binary is compiled by fmpy's way to build
a source FMU for this platform (CMake); `sources/` holds all it needs to be built again elsewhere.
"""

import logging
import shutil
import tempfile
import time
import zipfile
from pathlib import Path

from ..build import STAMP, Block, _build_one, _fmi3_block, _scoped_block, blocks, sources_digest
from ..errors import UserError
from ..resources import BLOCKS
from .variables import (
    Unsupported,
    build_description,
    c_guid,
    c_model_description,
    read_variables,
    variables_header,
    variables_source,
)

LOG = logging.getLogger(__name__)

#: the C side of the blocks: the FMI layer, the physics and the model files
C_SOURCES = BLOCKS / "c"
#: the files every C FMU carries in sources/ beside its model, and its FMI layer by FMI version
LAYER_FILES = ["wec_model.h", "wec_core.c", "wecphys.h", "wecphys.c"]
FMI_LAYER = {2: "wec_fmi2.c", 3: "wec_fmi3.c"}
#: the other files of blocks/c a model file needs beside it
MODEL_SOURCES = {
    "chain_buoy.c": ["linear_step.c"],
    "regular_wave.c": ["wave_train.c"],
    "irregular_wave.c": ["wave_train.c", "seastate.c"],
}
#: the standard FMI headers (fmpy ships them)
FMI_HEADERS = {
    2: ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"],
    3: ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"],
}
#: a step length for the DefaultExperiment of a block whose Python FMU declares none
DEFAULT_EXPERIMENT = {"startTime": 0.0, "stopTime": 20.0, "stepSize": 0.01}
#: compile the same arithmetic as the Python FMUs: no fused multiply-add, libm linked explicitly
CMAKE_OPTIONS = {"CMAKE_C_FLAGS:STRING": "-ffp-contract=off", "CMAKE_C_STANDARD_LIBRARIES:STRING": "-lm"}


def fmi_headers() -> Path:
    """The folder of the standard FMI headers fmpy ships."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def stage_sources(block: Block, xml_text: str, folder: Path, fmi: int = 2) -> str:
    """Write the C FMU's unzipped tree (modelDescription.xml and sources/) into folder; returns its GUID (FMI 3.0:
    its instantiation token)."""
    assert block.c_model is not None
    model_file, model_header = block.c_model
    sources = folder / "sources"
    sources.mkdir(parents=True)
    for name in FMI_HEADERS[fmi]:
        shutil.copy2(fmi_headers() / name, sources / name)
    headers = sorted(p.name for p in C_SOURCES.glob("*.h"))
    for name in LAYER_FILES + [FMI_LAYER[fmi]] + headers + [model_file] + MODEL_SOURCES.get(model_file, []):
        shutil.copy2(C_SOURCES / name, sources / name)
    for path in block.c_generated:
        shutil.copy2(path, sources / Path(path).name)
    variables = read_variables(xml_text)
    (sources / "variables.c").write_text(variables_source(variables))
    c_files = sorted(p.name for p in sources.glob("*.c"))
    content = {p.name: p.read_bytes() for p in sources.iterdir()}
    guid = c_guid(xml_text, content)
    (sources / "variables.h").write_text(variables_header(block.name, guid, model_header, variables, block.c_constants))
    (folder / "modelDescription.xml").write_text(c_model_description(xml_text, guid, c_files, DEFAULT_EXPERIMENT))
    if fmi == 3:
        (sources / "buildDescription.xml").write_text(build_description(block.name, c_files))
    return guid


def compile_binary(folder: Path, work: Path) -> Path:
    """Build folder's sources into binaries/<platform>/ the way fmpy builds a source FMU (its CMake project and
    settings, fmpy.build), with CMake's output kept unless it fails; returns the shared library."""
    import subprocess

    from fmpy.build import create_cmake_settings

    create_cmake_settings(folder, work, cmake_options=dict(CMAKE_OPTIONS))
    for command in (
        ["cmake", "-S", fmi_headers().as_posix(), "-B", work.as_posix()],
        ["cmake", "--build", work.as_posix(), "--target", "install", "--config", "Release"],
    ):
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError("compiling %s failed:\n%s%s" % (folder, done.stdout[-4000:], done.stderr[-4000:]))
    built = [p for p in (folder / "binaries").rglob("*") if p.suffix in (".so", ".dylib", ".dll")]
    if not built:
        raise RuntimeError("compiling %s gave no shared library" % folder)
    return built[0]


def zip_fmu(folder: Path, target: Path) -> Path:
    tmp = target.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                z.write(path, path.relative_to(folder).as_posix())
    tmp.replace(target)
    return target


def python_model_description(block: Block, build_dir: Path, fmi: int = 2) -> str:
    """The model description of the block's Python FMU (FMI 2.0 or 3.0), built from the same slave."""
    staged = _fmi3_block(block, build_dir) if fmi == 3 else block
    fmu = _build_one(_scoped_block(staged, build_dir, fmi), build_dir / "c" / ("python%d" % fmi), fmi)
    with zipfile.ZipFile(fmu) as z:
        return z.read("modelDescription.xml").decode("utf-8")


def build_c_fmu(block: Block, out_dir: Path, build_dir: Path, fmi: int = 2) -> Path:
    """The block's C FMU (FMI 2.0 or 3.0) in out_dir/<name>.fmu."""
    from fmpy.validation import validate_fmu

    xml_text = python_model_description(block, build_dir, fmi)
    with tempfile.TemporaryDirectory(prefix="wec-c-") as tmp:
        folder, work = Path(tmp) / "fmu", Path(tmp) / "cmake"
        work.mkdir()
        stage_sources(block, xml_text, folder, fmi)
        compile_binary(folder, work)
        fmu = zip_fmu(folder, out_dir / ("%s.fmu" % block.name))
    problems = validate_fmu(str(fmu))
    if problems:
        raise RuntimeError("%s does not validate: %s" % (fmu, "; ".join(problems)))
    return fmu


def build_c(sources=None, out_dir="fmus/c", build_dir=None, log=LOG.info, fmi=2, names=None) -> list[Path]:
    """Build the C FMUs (FMI 2.0 or 3.0) of the registry's blocks (default: every shipped one; those named in `names`
    only, if given) into out_dir; a block without a C model is said in the log and skipped. Returns the FMUs'
    paths."""
    if not any(shutil.which(cc) for cc in ("cc", "gcc", "clang")):
        raise UserError(
            "--target c",
            0,
            "",
            "no C compiler on PATH (cc, gcc or clang): install one (Debian: apt-get install gcc) to build the C FMUs",
        )
    out_dir, build_dir = Path(out_dir), Path(build_dir or "build")
    out_dir.mkdir(parents=True, exist_ok=True)
    stamp = out_dir / STAMP
    if stamp.exists():
        stamp.unlink()
    digest = sources_digest(fmi, "c")  # of the sources as the build starts (a file edited meanwhile is not in it)
    built = []
    found = blocks(sources, build_dir, log, names)
    for k, block in enumerate(found, 1):
        if block.c_model is None:
            log("[%d/%d] no C model for %s yet: only its Python FMU" % (k, len(found), block.name))
            continue
        t0 = time.perf_counter()
        try:
            fmu = build_c_fmu(block, out_dir, build_dir, fmi)
        except Unsupported as exc:
            log("[%d/%d] no C FMU for %s: %s" % (k, len(found), block.name, exc))
            continue
        log("[%d/%d] built %s (C, FMI %d.0, %.1f s)" % (k, len(found), fmu, fmi, time.perf_counter() - t0))
        built.append(fmu)
    if sources is None and names is None:
        stamp.write_text(digest + "\n")
    return built
