//! Where a study's chunks are stored as they finish: `OUT.parts/` beside the output `OUT`,
//! holding `study.txt` (the study's [description](super::Spec::describe)) and one
//! `chunk-NNNNNN.csv` per finished chunk (its rows as CSV, then a last line
//! `# rows COUNT fnv1a64 HASH` over the rows' bytes). Every file is written atomically. A
//! part whose last line is missing or does not match its rows (truncated, emptied or edited)
//! is an error naming the file, never a chunk counted as done.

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

fn trailer(body: &str) -> String {
    let rows = body.lines().count();
    format!("# rows {rows} fnv1a64 {:016x}\n", fnv1a(body.as_bytes()))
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
        let text = body.clone() + &trailer(&body);
        atomic_write(&self.path(k), text.as_bytes())
    }

    /// The stored rows of every chunk (`None`: not stored yet), each part checked whole and
    /// against `spec`.
    pub fn load(&self, spec: &Spec) -> Result<Vec<Option<Vec<Row>>>> {
        let mut done = Vec::with_capacity(spec.chunk_count() as usize);
        for k in 0..spec.chunk_count() {
            let path = self.path(k);
            let text = match std::fs::read_to_string(&path) {
                Ok(t) => t,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    done.push(None);
                    continue;
                }
                Err(e) => {
                    return Err(Error::invalid(
                        "parts",
                        format!("cannot read {}: {e}", path.display()),
                    ))
                }
            };
            let damaged = |what: &str| {
                Error::invalid(
                    "parts",
                    format!(
                        "{} is {what}: delete it to run chunk {k} again",
                        path.display()
                    ),
                )
            };
            let body_end = text.trim_end_matches('\n').rfind('\n').map_or(0, |i| i + 1);
            let (body, last) = text.split_at(body_end);
            if !last.starts_with("# rows ") {
                return Err(damaged("truncated (no checksum line)"));
            }
            if last != trailer(body) {
                return Err(damaged("truncated or edited (its checksum does not match)"));
            }
            let rows = csv::parse_rows(spec, body)
                .map_err(|e| Error::invalid("parts", format!("{}: {e}", path.display())))?;
            let expected = spec.chunk_tasks(k)?;
            if rows.iter().map(|r| r.task).ne(expected.iter().copied()) {
                return Err(damaged("not the rows of its chunk"));
            }
            done.push(Some(rows));
        }
        Ok(done)
    }
}
