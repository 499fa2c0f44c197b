"""Runs the code blocks of a Markdown file as a reader would, section by section.

* A section is the text under a `##` or `###` heading. Each gets its own empty directory as the
  working directory and one Python namespace shared by its ```python blocks, in order.
* ```sh blocks: every line is a shell command run in that directory with the CLI under test
  first on PATH as `samplekit`; it must exit with 0.
* ```toml blocks are read by the commands that follow: an HTML comment
  `<!-- readme: file NAME -->` just before the block names the file it is written to.
* `<!-- readme: setup COMMAND -->` before a block runs COMMAND first (a file the block reads,
  such as a photograph; the reader has their own).
* `<!-- readme: skip REASON -->` before a block leaves it out; the reason is required.
* Blocks without a language are text (a directory layout), not code.

`run(text, cli, workdir)` returns the failures as messages naming the section and the line.
"""

from __future__ import annotations

import contextlib
import io
import os
import pathlib
import re
import subprocess
import traceback

_DIRECTIVE = re.compile(r"<!--\s*readme:\s*(\w+)\s*(.*?)\s*-->")


def blocks(text: str):
    """(section, first line number, language, code, directives) for every fenced block."""
    section, pending, out = "top", [], []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^(#{2,3}) (.*)", line)
        if m:
            section, pending = m.group(2).strip(), []
        d = _DIRECTIVE.search(line)
        if d:
            pending.append((d.group(1), d.group(2)))
        if line.startswith("```"):
            lang = line[3:].strip()
            start = i + 1
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                i += 1
            out.append((section, start + 1, lang, "\n".join(lines[start:i]), pending))
            pending = []
        i += 1
    return out


def _shell_lines(code: str):
    for k, line in enumerate(code.split("\n")):
        if line.strip() and not line.lstrip().startswith("#"):
            yield k, line


def run(text: str, cli: str, workdir: pathlib.Path, timeout: float = 300) -> list[str]:
    bindir = workdir / "bin"
    bindir.mkdir(parents=True, exist_ok=True)
    link = bindir / "samplekit"
    if not link.exists():
        link.symlink_to(cli)
    env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    failures: list[str] = []
    namespaces: dict[str, dict] = {}
    dirs: dict[str, pathlib.Path] = {}

    def shell(section: str, where: str, command: str) -> None:
        r = subprocess.run(command, shell=True, cwd=dirs[section], env=env, capture_output=True, text=True,
                           timeout=timeout, executable="/bin/bash")
        if r.returncode != 0:
            failures.append(f"{section}, {where}: `{command.strip()}` exited with {r.returncode}: "
                            f"{(r.stderr or r.stdout).strip()[-400:]}")

    for section, line, lang, code, directives in blocks(text):
        if section not in dirs:
            dirs[section] = workdir / f"section{len(dirs)}"
            dirs[section].mkdir()
        kinds = dict(directives)
        if "skip" in kinds:
            if not kinds["skip"]:
                failures.append(f"{section}, line {line}: a skipped block needs a reason")
            continue
        for kind, arg in directives:
            if kind == "setup":
                shell(section, f"setup before line {line}", arg)
            elif kind != "file":
                failures.append(f"{section}, line {line}: unknown directive {kind!r}")
        if lang == "toml":
            if "file" not in kinds:
                failures.append(f"{section}, line {line}: a toml block needs <!-- readme: file NAME -->")
                continue
            (dirs[section] / kinds["file"]).write_text(code + "\n")
        elif lang == "sh":
            for k, command in _shell_lines(code):
                shell(section, f"line {line + k}", command)
        elif lang == "python":
            ns = namespaces.setdefault(section, {"__name__": "__readme__"})
            here = os.getcwd()
            os.chdir(dirs[section])
            try:
                with contextlib.redirect_stdout(io.StringIO()):
                    exec(compile(code, f"README {section} line {line}", "exec"), ns)
            except Exception:  # noqa: BLE001 (a snippet's failure of any kind is reported)
                failures.append(f"{section}, python block at line {line}: "
                                f"{traceback.format_exc(limit=-1).strip()[-600:]}")
            finally:
                os.chdir(here)
        elif lang:
            failures.append(f"{section}, line {line}: blocks in {lang!r} are not run; mark it skip or text")
    return failures
