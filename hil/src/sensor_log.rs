//! The recorded sensor log: a CSV file parsed whole before the first step (records split by
//! the csv crate, which replaced a hand-written line splitter).
//!
//! Format. A header line of column names, then one row per communication point, fields
//! separated by commas (CSV quoting allowed; blank lines and lines starting with `#` are skipped):
//! - `time` (first column, required): the communication point t in seconds, strictly increasing.
//! - `step_size` (optional second column): the communication step h taken from this row. With
//!   it, a master that steps with a fixed h can be replayed bit for bit (t + h need not be
//!   exactly the next row's time in floating point); each next time must still equal t + h to
//!   within 1e-6 h. Without it, h is the next row's time minus this row's.
//! - every other column names an input variable of the FMU; its value is set at t, before the
//!   step from t to t + h. Reals are decimal numbers (`nan`, `inf` allowed: the FMU decides),
//!   Integers decimal, Booleans `0`, `1`, `true` or `false`.
//!
//! The last row only ends the previous step: its inputs are not used and may be left empty
//! (`12.5,,,` or just `12.5`). N + 1 rows make N steps.

use crate::binding::{parse_value, Binding, Kind, Role, Value};
use crate::error::{io_at, Error, Result};
use crate::model::ModelDescription;
use std::path::{Path, PathBuf};

/// Name of the time column.
pub const TIME: &str = "time";
/// Name of the optional step-size column.
pub const STEP_SIZE: &str = "step_size";

/// A parsed sensor log: times, steps and the input rows, by FMI type, row-major.
#[derive(Clone, Debug)]
pub struct SensorLog {
    /// The input columns and their value references.
    pub binding: Binding,
    /// Communication points t_0..t_N (N + 1 values).
    pub time: Vec<f64>,
    /// Step sizes h_0..h_{N-1}.
    pub step: Vec<f64>,
    /// Real inputs, N rows of `binding.real.len()`.
    pub real: Vec<f64>,
    /// Integer inputs, N rows.
    pub integer: Vec<i32>,
    /// Boolean inputs, N rows.
    pub boolean: Vec<i32>,
}

/// The typed input values of one step.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    /// Real values, in the binding's Real order.
    pub real: &'a [f64],
    /// Integer values.
    pub integer: &'a [i32],
    /// Boolean values as 0/1.
    pub boolean: &'a [i32],
}

fn chunk<T>(v: &[T], width: usize, k: usize) -> &[T] {
    v.get(k * width..(k + 1) * width).unwrap_or(&[])
}

impl SensorLog {
    /// Number of steps (rows minus one).
    pub fn steps(&self) -> usize {
        self.step.len()
    }

    /// The inputs set at communication point `k` (empty slices past the end).
    pub fn row(&self, k: usize) -> Row<'_> {
        Row {
            real: chunk(&self.real, self.binding.real.len(), k),
            integer: chunk(&self.integer, self.binding.integer.len(), k),
            boolean: chunk(&self.boolean, self.binding.boolean.len(), k),
        }
    }

    /// Read and parse the log at `path` for the FMU described by `md`.
    pub fn read(path: &Path, md: &ModelDescription) -> Result<SensorLog> {
        let text = std::fs::read_to_string(path).map_err(io_at(path))?;
        SensorLog::parse(&text, md, path)
    }

    /// Parse log text; `path` only names the file in errors.
    pub fn parse(text: &str, md: &ModelDescription, path: &Path) -> Result<SensorLog> {
        let at = |line: usize, message: String| Error::Log { path: PathBuf::from(path), line, message };
        // The csv crate splits the records (CR LF or LF, `#` comment lines, blank lines, rows
        // of any length); what a field means is checked here, with the record's line.
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut records = reader.records().filter_map(|r| match r {
            Ok(rec) if rec.iter().all(str::is_empty) => None,
            Ok(rec) => Some(Ok((rec.position().map_or(0, |p| p.line() as usize), rec))),
            Err(e) => Some(Err(e)),
        });
        let csv_error = |e: csv::Error| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            at(line, format!("unreadable CSV: {e}"))
        };
        let (header_line, header) =
            records.next().transpose().map_err(csv_error)?.ok_or_else(|| at(1, "the log is empty".into()))?;
        let columns: Vec<&str> = header.iter().collect();
        if columns[0] != TIME {
            return Err(at(header_line, format!("the first column must be `{TIME}`, not {:?}", columns[0])));
        }
        let has_step = columns.get(1) == Some(&STEP_SIZE);
        let first_input = if has_step { 2 } else { 1 };
        let names = &columns[first_input..];
        let binding =
            Binding::resolve(md, names, Role::Input, "column").map_err(|e| at(header_line, e.to_string()))?;

        let header_len = text.lines().find(|l| !l.trim().is_empty()).map_or(1, str::len);
        let estimate = text.len() / header_len.max(1) + 2;
        let mut log = SensorLog {
            time: Vec::with_capacity(estimate),
            step: Vec::with_capacity(estimate),
            real: Vec::with_capacity(estimate * binding.real.len()),
            integer: Vec::with_capacity(estimate * binding.integer.len()),
            boolean: Vec::with_capacity(estimate * binding.boolean.len()),
            binding,
        };
        let mut given_steps: Vec<f64> = Vec::with_capacity(if has_step { estimate } else { 0 });
        let mut row_lines: Vec<usize> = Vec::with_capacity(estimate);
        let mut short_row: Option<usize> = None;
        for record in records {
            let (line, record) = record.map_err(csv_error)?;
            if let Some(short) = short_row {
                return Err(at(short, "only the last row may leave its inputs empty".into()));
            }
            let fields: Vec<&str> = record.iter().collect();
            let t = fields[0]
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite())
                .ok_or_else(|| at(line, format!("time {:?} is not a finite number", fields[0])))?;
            if let Some(&prev) = log.time.last() {
                if t <= prev {
                    return Err(at(line, format!("time {t} is not after the previous row's time {prev}")));
                }
            }
            log.time.push(t);
            row_lines.push(line);
            let rest_empty = fields[1..].iter().all(|f| f.is_empty());
            if rest_empty && fields.len() <= columns.len() {
                short_row = Some(line);
                continue;
            }
            if fields.len() != columns.len() {
                return Err(at(line, format!("{} fields, the header has {}", fields.len(), columns.len())));
            }
            if has_step {
                let h =
                    fields[1].parse::<f64>().ok().filter(|h| h.is_finite() && *h > 0.0).ok_or_else(|| {
                        at(line, format!("step_size {:?} is not a positive number", fields[1]))
                    })?;
                given_steps.push(h);
            }
            for (j, (field, slot)) in fields[first_input..].iter().zip(&log.binding.slots).enumerate() {
                let value = parse_value(slot.kind, field)
                    .map_err(|m| at(line, format!("column {} ({}): {m}", first_input + j + 1, names[j])))?;
                match value {
                    Value::Real(x) => log.real.push(x),
                    Value::Integer(x) => log.integer.push(x),
                    Value::Boolean(x) => log.boolean.push(x),
                }
            }
        }
        let rows = log.time.len();
        if rows < 2 {
            return Err(at(
                row_lines.last().copied().unwrap_or(header_line),
                format!("{rows} data row(s): a log needs at least two (N + 1 rows make N steps)"),
            ));
        }
        let n = rows - 1;
        log.real.truncate(n * log.binding.count(Kind::Real));
        log.integer.truncate(n * log.binding.count(Kind::Integer));
        log.boolean.truncate(n * log.binding.count(Kind::Boolean));
        for k in 0..n {
            let (t, next) = (log.time[k], log.time[k + 1]);
            let h = if has_step {
                let h = given_steps[k];
                if ((t + h) - next).abs() > 1e-6 * h {
                    return Err(at(
                        row_lines[k + 1],
                        format!("time {next} is not the previous time {t} plus its step_size {h}"),
                    ));
                }
                h
            } else {
                next - t
            };
            log.step.push(h);
        }
        log.time.shrink_to_fit();
        Ok(log)
    }
}

/// The inputs of each step that differ from the previous step's (all of them at step 0), as
/// value references and values, so a master may set only what changed: FMI inputs keep their
/// values until set again.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sparse<T> {
    /// Value references of the changed inputs, step after step.
    pub vr: Vec<u32>,
    /// Their values.
    pub value: Vec<T>,
    /// Where each step's entries start (N + 1 offsets).
    pub start: Vec<usize>,
}

impl<T> Sparse<T> {
    /// The changed value references and values of step `k` (empty past the end).
    pub fn row(&self, k: usize) -> (&[u32], &[T]) {
        match (self.start.get(k), self.start.get(k + 1)) {
            (Some(&a), Some(&b)) => (&self.vr[a..b], &self.value[a..b]),
            _ => (&[], &[]),
        }
    }
}

fn sparse<T: Copy>(vrs: &[u32], rows: &[T], steps: usize, same: impl Fn(&T, &T) -> bool) -> Sparse<T> {
    let w = vrs.len();
    // At most every value changes: reserve that once, so the size of the log does not change
    // how often this allocates.
    let cap = steps * w;
    let mut out = Sparse {
        vr: Vec::with_capacity(cap),
        value: Vec::with_capacity(cap),
        start: Vec::with_capacity(steps + 1),
    };
    for k in 0..steps {
        out.start.push(out.vr.len());
        for (j, &vr) in vrs.iter().enumerate() {
            let x = rows[k * w + j];
            if k == 0 || !same(&x, &rows[(k - 1) * w + j]) {
                out.vr.push(vr);
                out.value.push(x);
            }
        }
    }
    out.start.push(out.vr.len());
    out
}

/// The changed inputs of every step, by type (see [`Sparse`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Deltas {
    /// Real inputs (compared bit for bit, so a NaN or a sign of zero counts as a value).
    pub real: Sparse<f64>,
    /// Integer inputs.
    pub integer: Sparse<i32>,
    /// Boolean inputs.
    pub boolean: Sparse<i32>,
}

impl SensorLog {
    /// The inputs that change at each step.
    pub fn deltas(&self) -> Deltas {
        let n = self.steps();
        let b = &self.binding;
        Deltas {
            real: sparse(&b.real, &self.real, n, |a, b| a.to_bits() == b.to_bits()),
            integer: sparse(&b.integer, &self.integer, n, |a, b| a == b),
            boolean: sparse(&b.boolean, &self.boolean, n, |a, b| (*a != 0) == (*b != 0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SMALL;

    fn parse(text: &str) -> Result<SensorLog> {
        let md = ModelDescription::parse(SMALL).unwrap();
        SensorLog::parse(text, &md, Path::new("log.csv"))
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn rows_become_typed_steps() {
        let log = parse("time,u,n,flag\n0,1.5,3,1\n0.25,-2e-3,4,false\n# comment\n\n0.5,,,\n").unwrap();
        assert_eq!(log.steps(), 2);
        assert_eq!(log.time, [0.0, 0.25, 0.5]);
        assert_eq!(log.step, [0.25, 0.25]);
        assert_eq!(log.row(0).real, [1.5]);
        assert_eq!(
            (log.row(1).real, log.row(1).integer, log.row(1).boolean),
            (&[-2e-3][..], &[4][..], &[0][..])
        );
        assert!(log.row(2).real.is_empty());
        // A full last row is fine too; its values are not used.
        let full = parse("time,u\r\n0,1\r\n1,2\r\n2,3\r\n").unwrap();
        assert_eq!((full.steps(), full.real.as_slice()), (2, &[1.0, 2.0][..]));
        let time_only = parse("time,u\n0,1\n1\n").unwrap();
        assert_eq!(time_only.steps(), 1);
        // CSV as spreadsheets write it: quoted fields.
        let quoted = parse("\"time\",\"u\"\n0,\"1.5\"\n1,\n").unwrap();
        assert_eq!((quoted.steps(), quoted.row(0).real), (1, &[1.5][..]));
    }

    #[test]
    fn deltas_hold_only_what_changed() {
        let log = parse("time,u,n,flag\n0,1,3,1\n1,1,4,1\n2,-0,4,0\n3,0,4,0\n4,,,\n").unwrap();
        let d = log.deltas();
        assert_eq!(d.real.row(0), (&[1][..], &[1.0][..]));
        assert_eq!(d.real.row(1), (&[][..], &[][..]));
        assert_eq!(d.real.row(2).1[0].to_bits(), (-0.0f64).to_bits());
        // 0 after -0 is a different value.
        assert_eq!(d.real.row(3).0, [1]);
        assert_eq!((d.integer.row(1), d.integer.row(2)), ((&[2][..], &[4][..]), (&[][..], &[][..])));
        assert_eq!(d.boolean.row(2), (&[3][..], &[0][..]));
        assert_eq!(d.real.start.len(), 5);
        assert!(d.real.row(4).0.is_empty() && d.real.row(99).0.is_empty());
    }

    #[test]
    fn step_size_column_is_used_exactly() {
        let log = parse("time,step_size,u\n0.2,0.1,1\n0.3,0.1,2\n0.4,,\n").unwrap();
        assert_eq!(log.step, [0.1, 0.1]);
        // 0.3 - 0.2 is not 0.1 in binary: the given step is what the FMU gets.
        assert_ne!(0.3 - 0.2, 0.1);
        assert_eq!(parse("time,u\n0.2,1\n0.3,2\n0.4,\n").unwrap().step[0], 0.3 - 0.2);
        let e = err("time,step_size,u\n0,0.1,1\n0.3,0.1,2\n0.4,,\n");
        assert!(
            e.starts_with("log.csv:3: time 0.3 is not the previous time 0 plus its step_size 0.1"),
            "{e}"
        );
        assert!(err("time,step_size,u\n0,-1,1\n1,,\n").contains("step_size \"-1\" is not a positive"));
    }

    #[test]
    fn problems_name_line_and_column() {
        assert_eq!(err(""), "log.csv:1: the log is empty");
        assert!(err("t,u\n0,1\n").contains("first column must be `time`"));
        let e = err("time,u,bogus\n0,1,2\n1,,\n");
        assert_eq!(e, "log.csv:1: column bogus (#2) is not a variable of the FMU \"Small\"");
        assert!(err("time,y\n0,1\n1,2\n").contains("causality output, not input"));
        let e = err("time,u,n\n0,1,2\n1,x,3\n2,,\n");
        assert_eq!(e, "log.csv:3: column 2 (u): \"x\" is not a Real number");
        let e = err("time,u,n\n0,1,2.5\n1,,\n");
        assert_eq!(e, "log.csv:2: column 3 (n): \"2.5\" is not an Integer");
        assert!(err("time,u\n0,1\n0,2\n1,,\n").contains("log.csv:3: time 0 is not after"));
        assert!(err("time,u\nnan,1\n1,,\n").contains("not a finite number"));
        assert!(err("time,u\n0,1,2\n1,,\n").contains("log.csv:2: 3 fields, the header has 2"));
        assert!(err("time,u\n0,1\n1\n2,3\n3\n").contains("log.csv:3: only the last row"));
        assert!(err("time,u\n0,1\n").contains("at least two"));
    }
}
