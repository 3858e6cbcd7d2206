"""What meta.json says about the machine: the CPU, read from /proc/cpuinfo (README, Reproducibility)."""

from icelab.store.provenance import cpu, cpu_from_cpuinfo
from icelab.study.findings import machine

X86 = """processor\t: 0
vendor_id\t: AuthenticAMD
model name\t: AMD EPYC 7B13
flags\t\t: fpu sse4_1 sse4_2 fma avx avx2 bmi2

processor\t: 1
model name\t: AMD EPYC 7B13
flags\t\t: fpu sse4_1 sse4_2 fma avx avx2 bmi2
"""


def test_the_cpu_is_its_model_and_the_simd_flags_code_paths_follow():
    assert cpu_from_cpuinfo(X86) == "AMD EPYC 7B13 (avx2 fma sse4_2)"
    assert cpu_from_cpuinfo(X86.replace("avx2", "avx2 avx512f")) == "AMD EPYC 7B13 (avx512f avx2 fma sse4_2)"


def test_a_cpuinfo_without_a_model_names_none_and_the_process_still_names_one():
    assert cpu_from_cpuinfo("processor\t: 0\nflags\t: avx2\n") == ""
    assert cpu_from_cpuinfo("") == ""
    assert cpu()  # platform's processor or machine where /proc/cpuinfo names no model


def test_the_study_says_which_machine_generated_it():
    m = {"cpu": "AMD EPYC 7B13 (avx2 fma)", "platform": "Linux-x86_64", "python": "3.11.7", "packages": {"numpy": "2"}}
    text = machine({"machine": m})
    assert text.startswith("Generated on AMD EPYC 7B13 (avx2 fma), Linux-x86_64, Python 3.11.7, numpy 2.")
    assert "does not say" in machine({})


def test_package_versions_are_importlib_metadatas_for_every_installed_distribution():
    """icelab.fingerprint.package_version parses the metadata's headers only: the same Version as
    importlib.metadata for every distribution here, None for one that is not installed."""
    from importlib import metadata

    from icelab.fingerprint import package_version

    names = {d.metadata["Name"] for d in metadata.distributions()}
    assert len(names) > 10
    assert {n: package_version(n) for n in names} == {n: metadata.version(n) for n in names}
    assert package_version("no-such-distribution-icelab") is None


def test_the_git_state_comes_from_one_status_call_as_from_rev_parse_and_status():
    from icelab.store.provenance import _git, git_state, git_state_from_status

    head = "# branch.oid 8978c9f0\n# branch.head main\n# branch.upstream origin/main\n"
    assert git_state_from_status(head) == {"git_commit": "8978c9f0", "git_dirty": False}
    changed = head + "1 .M N... 100644 100644 100644 a1 a1 icelab/cli/quick.py\n"
    assert git_state_from_status(changed) == {"git_commit": "8978c9f0", "git_dirty": True}
    assert git_state_from_status("# branch.oid (initial)\n# branch.head main\n") is None  # no commit yet
    commit = _git("rev-parse", "HEAD")  # this checkout, the two calls it took before
    status = _git("status", "--porcelain", "--untracked-files=no")
    if not commit:
        assert git_state() == {"git_commit": None, "git_dirty": None}
    else:
        assert git_state() == {"git_commit": commit, "git_dirty": bool(status) if status is not None else None}


def test_the_code_fingerprint_hashes_every_source_file_of_the_package():
    """icelab.fingerprint.sources walks the package without its __pycache__ directories: the same files, in
    the same order, as sorted(rglob("*.py"))."""
    from pathlib import Path

    import icelab.fingerprint as fingerprint

    root = Path(fingerprint.__file__).parent
    assert fingerprint.sources(root) == sorted(root.rglob("*.py"))
