//! Training patterns and their CSV reader (RFC 4180 fields, named columns, typed errors
//! naming the row and column).

use crate::fuzzy::FuzzyError;
use std::borrow::Cow;
use std::io::BufRead;

/// Input–output training patterns, with the column names of the CSV they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset<const I: usize> {
    inputs: Vec<[f64; I]>,
    targets: Vec<f64>,
    names: Option<Vec<String>>,
}

impl<const I: usize> Dataset<I> {
    /// Patterns from inputs and targets of equal length, all finite.
    pub fn new(inputs: Vec<[f64; I]>, targets: Vec<f64>) -> Result<Self, FuzzyError> {
        if inputs.len() != targets.len() {
            return Err(FuzzyError::LengthMismatch {
                inputs: inputs.len(),
                targets: targets.len(),
            });
        }
        for (k, (x, y)) in inputs.iter().zip(&targets).enumerate() {
            if !(y.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(FuzzyError::Data {
                    row: k + 1,
                    reason: "values must be finite".into(),
                });
            }
        }
        Ok(Self {
            inputs,
            targets,
            names: None,
        })
    }

    /// Rows `x₁,…,x_I,y` of comma- (or whitespace-) separated numbers, with an optional
    /// header line of column names. Fields may be quoted as RFC 4180 has it (`"x 1","y"`,
    /// `""` for a quote inside quotes), on one line. Errors name the line: ragged rows,
    /// empty fields (`1,,3`, the column named), non-numbers, NaN or infinities, bytes that
    /// are not UTF-8, an unclosed quote.
    pub fn from_csv(text: &str) -> Result<Self, FuzzyError> {
        Self::from_reader(text.as_bytes())
    }

    /// [`from_csv`](Self::from_csv) line by line from a reader, holding only the parsed
    /// samples (`8 (I + 1)` bytes a row) and one line: for files larger than memory would
    /// hold as text. A leading UTF-8 byte-order mark is skipped; a first line that is not
    /// numeric is the header, and must name `I + 1` columns.
    pub fn from_reader(mut reader: impl BufRead) -> Result<Self, FuzzyError> {
        let (mut inputs, mut targets) = (Vec::new(), Vec::new());
        let mut names = None;
        let mut buf = Vec::new();
        for row in 1.. {
            let Some(t) = next_line(&mut reader, &mut buf, row)? else {
                break;
            };
            if t.is_empty() {
                continue;
            }
            let bad = |reason: String| FuzzyError::Data { row, reason };
            let mut x = [0.0; I];
            let mut y = 0.0;
            let mut count = 0;
            let mut numeric = true;
            for field in Fields::new(t) {
                let Ok(v) = field.map_err(|e| e.at(row))?.parse::<f64>() else {
                    numeric = false;
                    break;
                };
                if count < I {
                    x[count] = v;
                } else if count == I {
                    y = v;
                }
                count += 1;
            }
            if !numeric {
                if row == 1 {
                    let header = Fields::new(t)
                        .map(|f| f.map(|f| f.into_owned()).map_err(|e| e.at(row)))
                        .collect::<Result<Vec<String>, _>>()?;
                    if header.len() != I + 1 {
                        return Err(bad(format!(
                            "a header of {} names; expected {} ({I} inputs and 1 output)",
                            header.len(),
                            I + 1
                        )));
                    }
                    names = Some(header);
                    continue;
                }
                return Err(bad(format!("'{}' is not a row of numbers", clip(t))));
            }
            if count != I + 1 {
                return Err(bad(format!(
                    "{count} columns; expected {I} inputs and 1 output"
                )));
            }
            if !(y.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(bad("NaN or infinite value".into()));
            }
            inputs.push(x);
            targets.push(y);
        }
        // Growth by doubling leaves up to half the capacity unused.
        inputs.shrink_to_fit();
        targets.shrink_to_fit();
        Ok(Self {
            names,
            ..Self::new(inputs, targets)?
        })
    }

    /// The header's column names (`I` inputs, then the output), if the CSV had one.
    #[must_use]
    pub fn names(&self) -> Option<&[String]> {
        self.names.as_deref()
    }

    /// Number of patterns.
    #[must_use]
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// The input rows.
    #[must_use]
    pub fn inputs(&self) -> &[[f64; I]] {
        &self.inputs
    }

    /// The targets.
    #[must_use]
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The range `[min, max]` of each input.
    #[must_use]
    pub fn ranges(&self) -> [[f64; 2]; I] {
        let mut r = [[f64::INFINITY, f64::NEG_INFINITY]; I];
        for x in &self.inputs {
            for i in 0..I {
                r[i][0] = r[i][0].min(x[i]);
                r[i][1] = r[i][1].max(x[i]);
            }
        }
        r
    }
}

/// The columns of a CSV's first row of numbers (a header line before it is skipped), as
/// [`Dataset::from_reader`] splits it: what its `I + 1` must be. `None` when no line is
/// all numbers. Errors as [`Dataset::from_reader`]'s for the lines read (an empty field,
/// bytes that are not UTF-8, an unclosed quote).
pub fn csv_columns(mut reader: impl BufRead) -> Result<Option<usize>, FuzzyError> {
    let mut buf = Vec::new();
    for row in 1.. {
        let Some(t) = next_line(&mut reader, &mut buf, row)? else {
            break;
        };
        let mut count = 0;
        let mut numeric = !t.is_empty();
        for field in Fields::new(t) {
            if field.map_err(|e| e.at(row))?.parse::<f64>().is_err() {
                numeric = false;
                break;
            }
            count += 1;
        }
        if numeric {
            return Ok(Some(count));
        }
    }
    Ok(None)
}

/// Line `row` of `reader` into `buf`, as text without the byte-order mark (on line 1) and
/// surrounding whitespace; `None` at the end.
fn next_line<'b>(
    reader: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    row: usize,
) -> Result<Option<&'b str>, FuzzyError> {
    buf.clear();
    let read = reader
        .read_until(b'\n', buf)
        .map_err(|e| FuzzyError::Data {
            row,
            reason: format!("read error: {e}"),
        })?;
    if read == 0 {
        return Ok(None);
    }
    let line = std::str::from_utf8(buf).map_err(|e| FuzzyError::Data {
        row,
        reason: format!("byte {} of the line is not UTF-8", e.valid_up_to() + 1),
    })?;
    let line = if row == 1 {
        line.strip_prefix('\u{feff}').unwrap_or(line)
    } else {
        line
    };
    Ok(Some(line.trim()))
}

/// What is wrong with a field of a CSV line (its 1-based column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FieldError {
    /// Nothing between two commas, before the first or after the last, or `""`.
    Empty(usize),
    /// A quote that is not closed on the line.
    Unclosed(usize),
    /// Text right after a closing quote (`"a"b`).
    AfterQuote(usize),
}

impl FieldError {
    fn at(self, row: usize) -> FuzzyError {
        match self {
            Self::Empty(column) => FuzzyError::EmptyField { row, column },
            Self::Unclosed(column) => FuzzyError::Data {
                row,
                reason: format!("column {column}: a quote is not closed on the line"),
            },
            Self::AfterQuote(column) => FuzzyError::Data {
                row,
                reason: format!("column {column}: text after the closing quote"),
            },
        }
    }
}

/// A CSV line's fields (the line trimmed): separated by a comma (with any whitespace
/// around it) or by whitespace alone; a field may be quoted (RFC 4180: `""` inside the
/// quotes is one quote; commas and spaces inside are text). Borrowed from the line unless
/// it holds an escaped quote, so that rows of numbers are split without allocating.
struct Fields<'a> {
    rest: &'a str,
    column: usize,
    /// A comma was the last separator: a field must follow.
    after_comma: bool,
    done: bool,
}

impl<'a> Fields<'a> {
    fn new(line: &'a str) -> Self {
        Self {
            rest: line,
            column: 0,
            after_comma: false,
            done: false,
        }
    }

    /// The field at the start of `s` (not empty, not starting with a comma or space) and
    /// what follows it.
    fn split(&self, s: &'a str) -> Result<(Cow<'a, str>, &'a str), FieldError> {
        let Some(quoted) = s.strip_prefix('"') else {
            let end = s
                .find(|c: char| c == ',' || c.is_whitespace())
                .unwrap_or(s.len());
            return Ok((Cow::Borrowed(&s[..end]), &s[end..]));
        };
        let mut owned: Option<String> = None;
        let mut from = 0;
        loop {
            let k = from
                + quoted[from..]
                    .find('"')
                    .ok_or(FieldError::Unclosed(self.column))?;
            if quoted[k + 1..].starts_with('"') {
                owned
                    .get_or_insert_with(String::new)
                    .push_str(&quoted[from..=k]);
                from = k + 2;
                continue;
            }
            let field = match owned {
                None => Cow::Borrowed(&quoted[..k]),
                Some(mut o) => {
                    o.push_str(&quoted[from..k]);
                    Cow::Owned(o)
                }
            };
            let rest = &quoted[k + 1..];
            if rest.starts_with(|c: char| c != ',' && !c.is_whitespace()) {
                return Err(FieldError::AfterQuote(self.column));
            }
            return Ok((field, rest));
        }
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = Result<Cow<'a, str>, FieldError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let s = self.rest.trim_start();
        let empty = s.is_empty() || s.starts_with(',');
        if empty && !(self.after_comma || s.starts_with(',')) {
            // The end of the line after a field.
            self.done = true;
            return None;
        }
        self.column += 1;
        // An error ends the line.
        self.done = true;
        if empty {
            return Some(Err(FieldError::Empty(self.column)));
        }
        let (field, rest) = match self.split(s) {
            Ok(split) => split,
            Err(e) => return Some(Err(e)),
        };
        if field.is_empty() {
            return Some(Err(FieldError::Empty(self.column)));
        }
        let rest = rest.trim_start();
        match rest.strip_prefix(',') {
            Some(r) => (self.rest, self.after_comma) = (r, true),
            None => (self.rest, self.after_comma) = (rest, false),
        }
        self.done = false;
        Some(Ok(field))
    }
}

/// At most 80 characters of `s` (a message quoting a line of unknown length).
fn clip(s: &str) -> String {
    match s.char_indices().nth(80) {
        Some((k, _)) => format!("{}...", &s[..k]),
        None => s.to_string(),
    }
}
