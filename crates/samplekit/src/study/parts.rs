//! Where a study's chunks are stored as they finish: `OUT.parts/` beside the output `OUT`,
//! holding `study.txt` (the study's [description](super::Spec::describe)) and one
//! `chunk-NNNNNN.csv` per finished chunk (its rows as CSV, then a last line
//! `# rows COUNT tasks FIRST..END fnv1a64 HASH`: the row count, the chunk's task range and a
//! hash of the rows' bytes). Every file is written atomically. A part whose last line is
//! missing or does not match its rows (truncated, emptied or edited) or its chunk is never
//! counted as done: [`Parts::load`] removes it, names it in its report, and the chunk runs
//! again.

use super::{csv, Row, Spec};
use crate::error::{Error, Result};
use crate::files::atomic_write;
use std::path::{Path, PathBuf};

/// The parts directory of one study's output.
#[derive(Debug, Clone)]
pub struct Parts {
    dir: PathBuf,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

fn trailer(spec: &Spec, k: u64, body: &str) -> Result<String> {
    let rows = body.lines().count();
    let tasks = spec.chunk_tasks(k)?;
    let (first, end) = (
        tasks.first().copied().unwrap_or(0),
        tasks.last().map_or(0, |t| t + 1),
    );
    Ok(format!(
        "# rows {rows} tasks {first}..{end} fnv1a64 {:016x}\n",
        fnv1a(body.as_bytes())
    ))
}

/// What [`Parts::load`] found: the rows of every chunk (`None`: to run), and a line for each
/// damaged part it removed.
#[derive(Debug, Default)]
pub struct Loaded {
    /// Chunk k's stored rows, or `None` when it is to run.
    pub chunks: Vec<Option<Vec<Row>>>,
    /// One line per damaged part removed (its file and what was wrong).
    pub discarded: Vec<String>,
}

impl Parts {
    /// `OUT.parts/` for `out`, created (with its `study.txt`) or checked to be `spec`'s.
    pub fn open(spec: &Spec, out: &Path) -> Result<Parts> {
        let mut name = out.file_name().unwrap_or_default().to_os_string();
        name.push(".parts");
        let dir = out.with_file_name(name);
        std::fs::create_dir_all(&dir).map_err(|e| {
            Error::invalid("parts", format!("cannot create {}: {e}", dir.display()))
        })?;
        let stamp = dir.join("study.txt");
        let describe = spec.describe() + "\n";
        match std::fs::read_to_string(&stamp) {
            Ok(text) if text == describe => {}
            Ok(_) => {
                return Err(Error::invalid(
                    "parts",
                    format!(
                        "{} holds the chunks of another study: remove it or choose another output",
                        dir.display()
                    ),
                ))
            }
            Err(_) => atomic_write(&stamp, describe.as_bytes())?,
        }
        Ok(Parts { dir })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of chunk `k`.
    pub fn path(&self, k: u64) -> PathBuf {
        self.dir.join(format!("chunk-{k:06}.csv"))
    }

    /// Stores the rows of chunk `k`.
    pub fn save(&self, spec: &Spec, k: u64, rows: &[Row]) -> Result<()> {
        let body = csv::rows_csv(spec, rows);
        let text = body.clone() + &trailer(spec, k, &body)?;
        atomic_write(&self.path(k), text.as_bytes())
    }

    /// The stored rows of every chunk (`None`: not stored yet), each part checked whole and
    /// against `spec`. A damaged part is removed and reported in [`Loaded::discarded`]; its
    /// chunk is `None`, to run again. Only an unreadable directory is an error.
    pub fn load(&self, spec: &Spec) -> Result<Loaded> {
        let mut out = Loaded::default();
        for k in 0..spec.chunk_count() {
            let path = self.path(k);
            let text = match std::fs::read(&path) {
                Ok(t) => t,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    out.chunks.push(None);
                    continue;
                }
                Err(e) => {
                    return Err(Error::invalid(
                        "parts",
                        format!("cannot read {}: {e}", path.display()),
                    ))
                }
            };
            match self.check(spec, k, &text) {
                Ok(rows) => out.chunks.push(Some(rows)),
                Err(why) => {
                    std::fs::remove_file(&path).map_err(|e| {
                        Error::invalid("parts", format!("cannot remove {}: {e}", path.display()))
                    })?;
                    out.discarded.push(format!(
                        "{} was {why}: discarded, chunk {k} runs again",
                        path.display()
                    ));
                    out.chunks.push(None);
                }
            }
        }
        Ok(out)
    }

    /// The rows of part `k` if its bytes are a whole part of this chunk, else what is wrong.
    fn check(&self, spec: &Spec, k: u64, bytes: &[u8]) -> std::result::Result<Vec<Row>, String> {
        let text = std::str::from_utf8(bytes).map_err(|_| "not text".to_string())?;
        let body_end = text.trim_end_matches('\n').rfind('\n').map_or(0, |i| i + 1);
        let (body, last) = text.split_at(body_end);
        if !last.starts_with("# rows ") {
            return Err("truncated (no checksum line)".into());
        }
        if Ok(last) != trailer(spec, k, body).as_deref() {
            return Err("truncated or edited (its checksum or task range does not match)".into());
        }
        let rows = csv::parse_rows(spec, body).map_err(|e| format!("unreadable ({e})"))?;
        let expected = spec.chunk_tasks(k).map_err(|e| e.to_string())?;
        if rows.iter().map(|r| r.task).ne(expected.iter().copied()) {
            return Err("not the rows of its chunk".into());
        }
        Ok(rows)
    }
}
