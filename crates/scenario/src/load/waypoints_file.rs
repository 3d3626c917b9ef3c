//! `[reference] kind = "waypoints"` with `file = "points.csv"`: the CSV file is read (through
//! [`crate::read::read_input_file`], relative to the scenario file) and checked line by line,
//! and its points replace `file` in the scenario (so the resolved scenario holds them inline).
//!
//! The file: a header line `t,x` or `t,x,v` (time in s, position in m, velocity in m/s), then
//! one waypoint per line, times strictly increasing, at least two. Blank lines and lines
//! starting with `#` are skipped; spaces around fields are ignored. Every fault names the CSV
//! file's line and column.

use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use super::document::Document;
use crate::config::{ReferenceConfig, Scenario};
use crate::diagnostic::{ErrorClass, InvalidScenario, Location};
use crate::validate::num;

/// The key every fault of the file is reported under.
const KEY: &str = "reference.file";

/// Reads `reference.file` into `times`, `positions` (and `velocities`) and clears it, and
/// returns the file's bytes (for the provenance hash). Leaves the scenario as it is if there
/// is no file, or if inline points are given too (validation reports that conflict).
pub(super) fn read_into(
    doc: &Document<'_>,
    scenario: &mut Scenario,
) -> Result<Option<Vec<u8>>, Box<InvalidScenario>> {
    let ReferenceConfig::Waypoints(w) = &mut scenario.reference else {
        return Ok(None);
    };
    let Some(file) = w.file.clone() else {
        return Ok(None);
    };
    if w.times.is_some() || w.positions.is_some() || w.velocities.is_some() {
        return Ok(None);
    }
    let base = Path::new(doc.file).parent().unwrap_or(Path::new(""));
    let path = base.join(&file);
    let shown = path.display().to_string();
    let bytes = crate::read::read_input_file(&path).map_err(|e| {
        Box::new(doc.error(
            ErrorClass::Read,
            doc.value_location(KEY),
            format!("`{KEY}` = {file:?}: cannot read the waypoint file `{shown}`: {e}"),
            format!("{file:?}"),
            "a readable CSV file `t,x[,v]`, named relative to the scenario file".to_owned(),
        ))
    })?;
    let text = match crate::read::utf8_text(&bytes) {
        Ok(text) => text.to_owned(),
        Err(fault) => {
            let src = fault.lossy;
            let location = Location::new(&src, KEY, fault.offset..fault.offset + 1);
            return Err(csv_error(
                &shown,
                &src,
                ErrorClass::Syntax,
                location,
                format!(
                    "waypoint file `{shown}`: the byte at line {}, column {} is not UTF-8",
                    fault.line, fault.column
                ),
                "invalid UTF-8".to_owned(),
                "UTF-8 text",
            ));
        }
    };
    let points = parse(&shown, &text)?;
    w.times = Some(points.times);
    w.positions = Some(points.positions);
    w.velocities = points.velocities;
    w.file = None;
    Ok(Some(bytes))
}

/// The columns of a waypoint file.
#[derive(Debug, PartialEq)]
pub(crate) struct Points {
    pub times: Vec<f64>,
    pub positions: Vec<f64>,
    pub velocities: Option<Vec<f64>>,
}

fn csv_error(
    file: &str,
    src: &str,
    class: ErrorClass,
    location: Location,
    message: String,
    found: String,
    allowed: &str,
) -> Box<InvalidScenario> {
    let arc: Arc<str> = Arc::from(src);
    Box::new(InvalidScenario::new(
        class,
        file,
        &arc,
        location,
        message,
        found,
        allowed.to_owned(),
    ))
}

/// The fields of a line with their byte ranges in the whole text (spaces trimmed).
fn fields(line: &str, start: usize) -> Vec<(&str, Range<usize>)> {
    let mut out = Vec::new();
    let mut at = start;
    for f in line.split(',') {
        let lead = f.len() - f.trim_start().len();
        let t = f.trim();
        out.push((t, at + lead..at + lead + t.len()));
        at += f.len() + 1;
    }
    out
}

/// Parses and checks the text of a waypoint file named `file` (for messages).
pub(crate) fn parse(file: &str, text: &str) -> Result<Points, Box<InvalidScenario>> {
    let err = |class, span: Range<usize>, message: String, found: String, allowed: &str| {
        csv_error(
            file,
            text,
            class,
            Location::new(text, KEY, span),
            message,
            found,
            allowed,
        )
    };
    let mut lines = Vec::new();
    let mut offset = 0;
    for (i, raw) in text.split('\n').enumerate() {
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let trimmed = line.trim();
        if !trimmed.is_empty() && !trimmed.starts_with('#') {
            lines.push((i + 1, line, offset));
        }
        offset += raw.len() + 1;
    }
    let Some(&(header_line, header, header_at)) = lines.first() else {
        return Err(err(
            ErrorClass::MissingKey,
            0..0,
            format!("waypoint file `{file}` is empty: it needs a header `t,x` or `t,x,v` and at least 2 waypoints"),
            "an empty file".to_owned(),
            "a header `t,x` or `t,x,v`, then one waypoint per line",
        ));
    };
    let names: Vec<&str> = fields(header, header_at).iter().map(|f| f.0).collect();
    let columns = match names.as_slice() {
        ["t", "x"] => 2,
        ["t", "x", "v"] => 3,
        _ => {
            return Err(err(
                ErrorClass::Syntax,
                header_at..header_at + header.len(),
                format!("waypoint file `{file}`, line {header_line}: the header is `{}`, not `t,x` or `t,x,v`", header.trim()),
                format!("`{}`", header.trim()),
                "`t,x` (time s, position m) or `t,x,v` (and velocity m/s)",
            ))
        }
    };
    let mut cols: [Vec<f64>; 3] = Default::default();
    for &(n, line, at) in &lines[1..] {
        let f = fields(line, at);
        if f.len() != columns {
            return Err(err(
                ErrorClass::WrongLength,
                at..at + line.len(),
                format!(
                    "waypoint file `{file}`, line {n}: {} field(s), but the header `{}` has {columns}",
                    f.len(),
                    header.trim()
                ),
                format!("{} field(s)", f.len()),
                &format!("{columns} comma-separated numbers"),
            ));
        }
        for (k, (s, span)) in f.into_iter().enumerate() {
            let name = ["t", "x", "v"][k];
            let value: f64 = s.parse().map_err(|_| {
                err(
                    ErrorClass::WrongType,
                    span.clone(),
                    format!("waypoint file `{file}`, line {n}: `{name}` = `{s}` is not a number"),
                    format!("`{s}`"),
                    "a decimal number",
                )
            })?;
            if !value.is_finite() {
                return Err(err(
                    ErrorClass::NotFinite,
                    span,
                    format!(
                        "waypoint file `{file}`, line {n}: `{name}` is {s}: numbers must be finite"
                    ),
                    format!("`{s}`"),
                    "a finite number",
                ));
            }
            if k == 0 {
                if let Some(&prev) = cols[0].last() {
                    if value <= prev {
                        return Err(err(
                            ErrorClass::OutOfRange,
                            span,
                            format!(
                                "waypoint file `{file}`, line {n}: t = {} s is not after the previous waypoint's t = {} s: \
                                 times must be strictly increasing",
                                num(value),
                                num(prev)
                            ),
                            num(value),
                            &format!("> {} s", num(prev)),
                        ));
                    }
                }
            }
            cols[k].push(value);
        }
    }
    if cols[0].len() < 2 {
        let end = lines.last().map_or(header_at, |&(_, l, at)| at + l.len());
        return Err(err(
            ErrorClass::WrongLength,
            header_at..end,
            format!(
                "waypoint file `{file}` has {} waypoint(s) after its header (line {header_line}): at least 2 are needed",
                cols[0].len()
            ),
            format!("{} waypoint(s)", cols[0].len()),
            "at least 2 waypoints",
        ));
    }
    let [times, positions, velocities] = cols;
    Ok(Points {
        times,
        positions,
        velocities: (columns == 3).then_some(velocities),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fault(text: &str) -> Box<InvalidScenario> {
        parse("p.csv", text).unwrap_err()
    }

    #[test]
    fn reads_two_and_three_columns_with_comments_and_crlf() {
        let p = parse(
            "p.csv",
            "# from a test\r\nt, x\r\n0,1\r\n\r\n2.5 , -3e-1\r\n",
        )
        .unwrap();
        assert_eq!(p.times, vec![0.0, 2.5]);
        assert_eq!(p.positions, vec![1.0, -0.3]);
        assert_eq!(p.velocities, None);
        let p = parse("p.csv", "t,x,v\n0,1,2\n1,2,3\n").unwrap();
        assert_eq!(p.velocities, Some(vec![2.0, 3.0]));
    }

    /// Every fault names the file's line (and the column of the field).
    #[test]
    fn faults_name_the_line_and_column() {
        let e = fault("t,x\n0,0\n1,abc\n");
        assert_eq!(
            (e.class, e.location.line, e.location.column),
            (ErrorClass::WrongType, 3, 3)
        );
        assert!(e.message.contains("line 3"), "{}", e.message);
        assert_eq!(e.file, "p.csv");
        let e = fault("t,x\n0,0\n1,1\n1,2\n");
        assert_eq!((e.class, e.location.line), (ErrorClass::OutOfRange, 4));
        let e = fault("t,x\n0,0\n1\n");
        assert_eq!((e.class, e.location.line), (ErrorClass::WrongLength, 3));
        let e = fault("time,pos\n0,0\n");
        assert_eq!((e.class, e.location.line), (ErrorClass::Syntax, 1));
        let e = fault("t,x\n0,nan\n1,1\n");
        assert_eq!((e.class, e.location.line), (ErrorClass::NotFinite, 2));
        let e = fault("t,x\n0,0\n");
        assert_eq!(e.class, ErrorClass::WrongLength);
        assert_eq!(fault("\n# only a comment\n").class, ErrorClass::MissingKey);
    }
}
