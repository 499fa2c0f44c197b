"""The public Python API is what the docs list, and each public function and class carries a
numpydoc docstring with an example (the examples themselves run under
``pytest --doctest-modules --pyargs samplekit``, which the test command runs)."""

import inspect

import samplekit
from samplekit import metrics, plot, qmc
from samplekit import studies

PUBLIC = {
    samplekit: samplekit.__all__,
    metrics: metrics.__all__,
    qmc: ["discrepancy", "update_discrepancy", "geometric_discrepancy", "Sobol", "Halton",
          "LatinHypercube", "PoissonDisk", "Lattice", "Kronecker", "PMJ02", "Hammersley", "CMJ", "Stratified"],
    plot: ["scatter", "periodogram", "radial_spectrum", "convergence"],
    studies: ["study", "load", "summary_text"],
}


def test_the_namespace_is_what_the_docs_list():
    assert dir(samplekit) == sorted([*samplekit.__all__, "qmc", "plot", "studies", "__version__"])
    for name in ("np", "Any", "secrets", "warnings", "annotations", "reconstruction"):
        assert not hasattr(samplekit, name), name


def _sections(obj) -> list[str]:
    """The numpydoc sections a public callable's docstring must have."""
    if obj in (metrics.Measurement, metrics.StarDiscrepancy):  # result records: fields, no call
        return ["Attributes"]
    if inspect.isclass(obj):
        return ["Parameters", "Examples"]
    return (["Parameters"] if inspect.signature(obj).parameters else []) + ["Returns", "Examples"]


def test_every_public_callable_has_a_numpydoc_docstring_with_an_example():
    missing = []
    for module, names in PUBLIC.items():
        for name in names:
            obj = getattr(module, name)
            if not callable(obj):
                continue
            doc = inspect.getdoc(obj) or ""
            for section in _sections(obj):
                if f"{section}\n{'-' * len(section)}" not in doc:
                    missing.append(f"{module.__name__}.{name}: no {section}")
    assert not missing, "\n".join(missing)


def test_a_missing_extra_names_the_pip_command():
    import subprocess
    import sys

    code = ("import sys; sys.modules['pandas'] = None\n"
            "import samplekit\n"
            "try:\n"
            "    samplekit.study({'patterns': ['sobol'], 'log2_n': [4, 5], 'seeds': 2, 'integrands': ['gauss']})\n"
            "except ImportError as e:\n"
            "    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "samplekit.study needs pandas: pip install 'samplekit[study]'", (r.stdout, r.stderr)
