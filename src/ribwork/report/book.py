"""Build the Jupyter Book (1.x) report strictly and offline."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from ribwork.errors import RibworkInputError

def stage_book_sources(sources: list[str], book_src: str | Path, book_dir: str | Path) -> Path:
    """Copy the book's sources (files under ``book_src``) into ``book_dir`` unless they are already there.

    The chapters refer to results as ``../results/...``, so the book must sit beside the
    ``results/`` folder of the Snakemake working directory.
    """
    book_src, book_dir = Path(book_src).resolve(), Path(book_dir).resolve()
    for source in map(Path, sources):
        if not source.resolve().is_relative_to(book_src):
            raise RibworkInputError(f"{source}: a report source outside the book's folder {book_src}; "
                                    "declare only files under it")
    if book_src != book_dir:
        for source in map(Path, sources):
            target = book_dir / source.resolve().relative_to(book_src)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    return book_dir


def write_toc(book_toc: str, chapters: list, toc_yml: str) -> None:
    """Write ``toc_yml``: the book's table of contents ``book_toc`` with the optional ``chapters`` inserted, each a
    pair (chapter file without ``.md``, the chapter it follows): the chapters the configuration switched on.

    The book builds only the files its table of contents lists, so a chapter left out is not built at all."""
    import yaml

    from ribwork.atomic import write_text

    toc = yaml.safe_load(Path(book_toc).read_text(encoding="utf-8"))
    entries = list(toc.get("chapters", [])) if isinstance(toc, dict) else []
    for chapter, after in chapters:
        files = [entry.get("file") for entry in entries]
        if chapter in files:
            raise RibworkInputError(f"{book_toc}: lists '{chapter}' already; an optional chapter stays out of the "
                                    "book's own table of contents (the configuration adds it)")
        if after not in files:
            raise RibworkInputError(f"{book_toc}: no chapter '{after}' to put '{chapter}' after; list it under "
                                    "'chapters' or name another one")
        entries.insert(files.index(after) + 1, {"file": chapter})
    toc["chapters"] = entries
    write_text(toc_yml, "# written by ribwork.report.book.write_toc: the book's _toc.yml with the chapters the "
                        "configuration switched on\n" + yaml.safe_dump(toc, sort_keys=False))


def build_book(sources: list[str], chapter_inputs: list[str], book_src: str, book_dir: str, index_html: str,
               toc_yml: str | None = None) -> None:
    """Run ``jupyter-book build --builder html -W -n --keep-going`` on the staged ``sources``
    (chapters, table of contents, book configuration, stylesheets).

    ``chapter_inputs``: the results files the chapters include (tables, figures, findings); each
    must exist, or the build stops naming it before Jupyter Book runs. Warnings are errors (a
    missing figure or a dangling reference fails the build). ``toc_yml``: a table of contents
    written by :func:`write_toc` (the book's own with the optional chapters the configuration
    switched on) to build instead of the book's ``_toc.yml``.
    """
    missing = [path for path in chapter_inputs if not Path(path).exists()]
    if missing:
        raise RibworkInputError(f"the report's chapters include {len(missing)} result file(s) not found: "
                                f"{', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}; run the "
                                "workflow's rules that write them (snakemake report/_build/html/index.html)")
    book = stage_book_sources(sources, book_src, book_dir)
    jb = Path(sys.executable).with_name("jupyter-book")
    command = [str(jb) if jb.exists() else "jupyter-book", "build", "--builder", "html",
               "-W", "-n", "--keep-going", str(book)]
    if toc_yml is not None:
        command[-1:-1] = ["--toc", str(Path(toc_yml).resolve())]
    build_dir = book / "_build"
    if build_dir.exists():
        # A stale build could hide a missing page; start clean.
        shutil.rmtree(build_dir)
    done = subprocess.run(command, capture_output=True, text=True)
    print(done.stdout[-20000:])
    print(done.stderr[-20000:], file=sys.stderr)
    if done.returncode != 0:
        raise RibworkInputError(f"the report build failed (jupyter-book exit {done.returncode}); "
                                f"see the warnings above: {done.stderr[-1500:]}")
    built = build_dir / "html" / "index.html"
    if Path(index_html).resolve() != built.resolve() or not built.exists():
        raise RibworkInputError(f"the report build wrote no {index_html}")
