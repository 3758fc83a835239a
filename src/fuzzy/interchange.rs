//! Conversions between the two TSK evaluators and the `.fis` format: a parsed file becomes
//! a [`DynTsk`] (any layout), which becomes a [`Tsk`] where it fits the const layout; a
//! [`Tsk`] writes its own `.fis` text.

use super::fis::{FisFile, parse, parse_bytes};
use super::rule::Linear;
use super::tsk::{Input, Rule, Tsk};
use super::{DynTsk, FuzzyError};
use std::fmt::Write as _;

impl<const I: usize, const M: usize> Tsk<I, M> {
    /// Read a `.fis` file's text into a system of this layout (`I` inputs of `M` functions,
    /// one linear or constant output, `prod` AND, `wtaver`, AND-connected rules).
    pub fn from_fis(text: &str) -> Result<Self, FuzzyError> {
        Self::from_fis_file(&parse(text)?)
    }

    /// [`from_fis`](Self::from_fis) from the file's bytes ([`parse_bytes`]).
    pub fn from_fis_bytes(bytes: &[u8]) -> Result<Self, FuzzyError> {
        Self::from_fis_file(&parse_bytes(bytes)?)
    }

    /// Convert a parsed file ([`DynTsk::from_fis_file`]), checking that it fits this
    /// layout.
    pub fn from_fis_file(file: &FisFile) -> Result<Self, FuzzyError> {
        Self::from_dyn(&DynTsk::from_fis_file(file)?)
    }

    /// The same system in this layout: errors unless it has `I` inputs of `M` functions.
    pub fn from_dyn(sys: &DynTsk) -> Result<Self, FuzzyError> {
        let layout = |what: String, found: usize, expected: usize| {
            if found == expected {
                Ok(())
            } else {
                Err(FuzzyError::Layout {
                    what,
                    found,
                    expected,
                })
            }
        };
        layout("inputs".into(), sys.inputs().len(), I)?;
        for (i, v) in sys.inputs().iter().enumerate() {
            layout(
                format!("membership functions of input {}", i + 1),
                v.mfs.len(),
                M,
            )?;
        }
        let inputs: [Input<M>; I] = std::array::from_fn(|i| {
            let v = &sys.inputs()[i];
            Input {
                name: v.name.clone(),
                range: v.range,
                labels: std::array::from_fn(|m| v.labels[m].clone()),
                mfs: std::array::from_fn(|m| v.mfs[m]),
            }
        });
        let consequents = sys
            .consequents()
            .iter()
            .map(|p| Linear {
                coeffs: std::array::from_fn(|i| p[i]),
                constant: p[I],
            })
            .collect();
        let rules = sys
            .rules()
            .iter()
            .map(|r| Rule {
                antecedent: std::array::from_fn(|i| r.antecedent[i]),
                consequent: r.consequent,
                weight: r.weight,
            })
            .collect();
        let (out_name, out_range) = sys.output();
        Self::new(
            sys.name.clone(),
            inputs,
            out_name,
            out_range,
            sys.consequent_labels().to_vec(),
            consequents,
            rules,
        )
    }

    /// The system as `.fis` text, every number with 17 significant digits, so that
    /// [`from_fis`](Self::from_fis) reads back an equal system. Errors, writing nothing,
    /// for a name or label the format cannot hold: one with a control character (a line
    /// break would end the line), or a function label with a `:` (it ends the label).
    ///
    /// ```
    /// use basedamp::fuzzy::Tsk;
    /// let mut fis = Tsk::<2, 3>::grid([[-1.0, 1.0], [0.0, 2.0]]).unwrap();
    /// assert_eq!(Tsk::from_fis(&fis.to_fis().unwrap()).unwrap(), fis);
    /// fis.name = "two\nlines".into();
    /// assert!(fis.to_fis().is_err());
    /// ```
    pub fn to_fis(&self) -> Result<String, FuzzyError> {
        self.check_names()?;
        Ok(self.fis_text())
    }

    /// Every name and label can be written and read back.
    fn check_names(&self) -> Result<(), FuzzyError> {
        let refuse = |owner: String, name: &str, reason| {
            Err(FuzzyError::UnwritableName {
                owner,
                name: name.to_string(),
                reason,
            })
        };
        let check = |owner: &dyn Fn() -> String, name: &str, label: bool| {
            if name.chars().any(char::is_control) {
                refuse(
                    owner(),
                    name,
                    "it contains a control character (a line break?)",
                )
            } else if label && name.contains(':') {
                refuse(owner(), name, "a label cannot contain ':'")
            } else {
                Ok(())
            }
        };
        check(&|| "the system".into(), &self.name, false)?;
        for (i, input) in self.inputs().iter().enumerate() {
            check(&|| format!("input {}", i + 1), &input.name, false)?;
            for (m, label) in input.labels.iter().enumerate() {
                check(
                    &|| format!("input {} function {}", i + 1, m + 1),
                    label,
                    true,
                )?;
            }
        }
        check(&|| "the output".into(), self.output().0, false)?;
        for (k, label) in self.consequent_labels().iter().enumerate() {
            check(&|| format!("output function {}", k + 1), label, true)?;
        }
        Ok(())
    }

    /// The `.fis` text, names unchecked.
    fn fis_text(&self) -> String {
        let num = |v: f64| format!("{v:.16e}");
        let vec = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ");
        let mut s = String::new();
        let (out_name, out_range) = self.output();
        // Writing to a String cannot fail.
        let _ = writeln!(
            s,
            "[System]\nName='{}'\nType='sugeno'\nVersion=2.0\nNumInputs={I}\nNumOutputs=1\nNumRules={}",
            self.name,
            self.rules().len()
        );
        let _ = writeln!(
            s,
            "AndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='wtaver'"
        );
        for (i, input) in self.inputs().iter().enumerate() {
            let _ = writeln!(
                s,
                "\n[Input{}]\nName='{}'\nRange=[{}]\nNumMFs={M}",
                i + 1,
                input.name,
                vec(&input.range)
            );
            for (m, mf) in input.mfs.iter().enumerate() {
                let (p, n) = mf.params();
                let _ = writeln!(
                    s,
                    "MF{}='{}':'{}',[{}]",
                    m + 1,
                    input.labels[m],
                    mf.kind(),
                    vec(&p[..n])
                );
            }
        }
        let _ = writeln!(
            s,
            "\n[Output1]\nName='{out_name}'\nRange=[{}]\nNumMFs={}",
            vec(&out_range),
            self.consequents().len()
        );
        for (k, c) in self.consequents().iter().enumerate() {
            let mut p = c.coeffs.to_vec();
            p.push(c.constant);
            let _ = writeln!(
                s,
                "MF{}='{}':'linear',[{}]",
                k + 1,
                self.consequent_labels()[k],
                vec(&p)
            );
        }
        let _ = writeln!(s, "\n[Rules]");
        for r in self.rules() {
            let ante: Vec<String> = r
                .antecedent
                .iter()
                .map(|a| a.map_or(0, |m| m + 1).to_string())
                .collect();
            let _ = writeln!(
                s,
                "{}, {} ({}) : 1",
                ante.join(" "),
                r.consequent + 1,
                num(r.weight)
            );
        }
        s
    }
}
