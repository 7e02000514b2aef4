//! Parameter declarations: name, type (given by the default), description and constraints.
//!
//! Every node declares every parameter it reads, so `ros2 param list` shows them and so
//! unknown or ill-typed entries in a params file can be rejected instead of ignored.

use std::fmt;

use super::value::{fmt_f64, ParamType, ParamValue};

/// A check on a parameter's value beyond its type. Range and set constraints apply to each
/// element of an array parameter.
#[derive(Debug, Clone)]
pub enum Constraint {
    /// Inclusive range for doubles and double-array elements; NaN never satisfies it.
    DoubleRange {
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// Inclusive range for integers and integer-array elements.
    IntegerRange {
        /// Smallest allowed value.
        min: i64,
        /// Largest allowed value.
        max: i64,
    },
    /// The allowed values of a string (or of each string-array element).
    OneOf(Vec<String>),
    /// Inclusive bounds on an array's length.
    ArrayLen {
        /// Fewest elements.
        min: usize,
        /// Most elements.
        max: usize,
    },
    /// Strictly increasing elements (integer or double arrays), e.g. spanwise stations.
    Increasing,
    /// Any other rule; `check` returns the reason when the value is rejected.
    Custom {
        /// What the rule demands, for descriptions ("stations start at 0").
        what: String,
        /// The check.
        check: fn(&ParamValue) -> Result<(), String>,
    },
}

impl Constraint {
    /// Whether the constraint makes sense for a parameter of type `t`.
    pub fn applies_to(&self, t: ParamType) -> bool {
        use ParamType as T;
        match self {
            Constraint::DoubleRange { .. } => matches!(t, T::Double | T::DoubleArray),
            Constraint::IntegerRange { .. } => matches!(t, T::Integer | T::IntegerArray),
            Constraint::OneOf(_) => matches!(t, T::String | T::StringArray),
            Constraint::ArrayLen { .. } => t.is_array(),
            Constraint::Increasing => matches!(t, T::IntegerArray | T::DoubleArray),
            Constraint::Custom { .. } => true,
        }
    }

    /// Checks a value (already of the declared type); the error says why it fails.
    pub fn check(&self, v: &ParamValue) -> Result<(), String> {
        // Elementwise rules report the first failing element by index, because arrays can
        // be long and the file position only points at the array's start.
        fn each<T: Copy>(
            xs: &[T],
            ok: impl Fn(T) -> bool,
            show: impl Fn(T) -> String,
            rule: &str,
        ) -> Result<(), String> {
            match xs.iter().position(|&x| !ok(x)) {
                None => Ok(()),
                Some(i) if xs.len() == 1 => Err(format!("{} is outside {rule}", show(xs[i]))),
                Some(i) => Err(format!("element {i} ({}) is outside {rule}", show(xs[i]))),
            }
        }
        match (self, v) {
            (Constraint::DoubleRange { min, max }, ParamValue::Double(d)) => each(
                &[*d],
                |x| x >= *min && x <= *max,
                fmt_f64,
                &self.to_string(),
            ),
            (Constraint::DoubleRange { min, max }, ParamValue::DoubleArray(xs)) => {
                each(xs, |x| x >= *min && x <= *max, fmt_f64, &self.to_string())
            }
            (Constraint::IntegerRange { min, max }, ParamValue::Integer(i)) => each(
                &[*i],
                |x| x >= *min && x <= *max,
                |x| x.to_string(),
                &self.to_string(),
            ),
            (Constraint::IntegerRange { min, max }, ParamValue::IntegerArray(xs)) => each(
                xs,
                |x| x >= *min && x <= *max,
                |x| x.to_string(),
                &self.to_string(),
            ),
            (Constraint::OneOf(set), ParamValue::String(s)) => one_of(set, s, None),
            (Constraint::OneOf(set), ParamValue::StringArray(xs)) => xs
                .iter()
                .enumerate()
                .try_for_each(|(i, s)| one_of(set, s, Some(i))),
            (Constraint::ArrayLen { min, max }, v) => match v.array_len() {
                Some(n) if n < *min || n > *max => {
                    Err(format!("the array has {n} elements; {self}"))
                }
                _ => Ok(()),
            },
            (Constraint::Increasing, ParamValue::DoubleArray(xs)) => {
                increasing(xs, |x| fmt_f64(*x))
            }
            (Constraint::Increasing, ParamValue::IntegerArray(xs)) => {
                increasing(xs, |x| x.to_string())
            }
            (Constraint::Custom { check, .. }, v) => check(v),
            // Not applicable: declarations are validated by `resolve`, so nothing to check.
            _ => Ok(()),
        }
    }
}

fn one_of(set: &[String], s: &str, index: Option<usize>) -> Result<(), String> {
    if set.iter().any(|x| x == s) {
        return Ok(());
    }
    let which = index.map_or(String::new(), |i| format!("element {i} "));
    Err(format!("{which}{s:?} is not one of {}", list(set)))
}

fn list(set: &[String]) -> String {
    let quoted: Vec<String> = set.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(", "))
}

fn increasing<T: PartialOrd>(xs: &[T], show: impl Fn(&T) -> String) -> Result<(), String> {
    match xs
        .windows(2)
        .position(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
    {
        None => Ok(()),
        Some(i) => Err(format!(
            "elements must increase strictly, but element {} ({}) is not less than element {} ({})",
            i,
            show(&xs[i]),
            i + 1,
            show(&xs[i + 1])
        )),
    }
}

impl fmt::Display for Constraint {
    /// The rule in words, as `ros2 param describe` would list it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Constraint::DoubleRange { min, max } => {
                write!(f, "[{}, {}]", fmt_f64(*min), fmt_f64(*max))
            }
            Constraint::IntegerRange { min, max } => write!(f, "[{min}, {max}]"),
            Constraint::OneOf(set) => write!(f, "one of {}", list(set)),
            Constraint::ArrayLen { min, max } if min == max => write!(f, "exactly {min} elements"),
            Constraint::ArrayLen { min, max } if *max == usize::MAX => {
                write!(f, "at least {min} elements")
            }
            Constraint::ArrayLen { min, max } => write!(f, "{min} to {max} elements"),
            Constraint::Increasing => f.write_str("strictly increasing"),
            Constraint::Custom { what, .. } => f.write_str(what),
        }
    }
}

/// A custom check for integer arrays whose entries name things (harmonics): no value
/// twice, the second occurrence named by index.
pub fn each_once(v: &ParamValue) -> Result<(), String> {
    if let ParamValue::IntegerArray(a) = v {
        for (i, x) in a.iter().enumerate() {
            if let Some(first) = a[..i].iter().position(|y| y == x) {
                return Err(format!(
                    "element {i} ({x}) repeats element {first}: each value once"
                ));
            }
        }
    }
    Ok(())
}

/// A parameter declaration. The type is that of `default`.
///
/// ```
/// use acf_common::ParamDecl;
/// let d = ParamDecl::double("rotor.lock_number", 5.5, "Lock number gamma (Table 1)").range(0.0, 50.0);
/// assert_eq!(d.name, "rotor.lock_number");
/// ```
#[derive(Debug, Clone)]
pub struct ParamDecl {
    /// Dotted parameter name (`rotor.blades`).
    pub name: String,
    /// Default value; also fixes the parameter's type.
    pub default: ParamValue,
    /// One-line description (with the paper's symbol or table where there is one).
    pub description: String,
    /// Checks beyond the type; all must pass.
    pub constraints: Vec<Constraint>,
    /// Read-only parameters may be set from files and `-p` at start-up but not while the
    /// node runs, like rclcpp's `read_only` descriptor flag.
    pub read_only: bool,
}

impl ParamDecl {
    /// A declaration with the given default (which fixes the type).
    pub fn new(name: &str, default: ParamValue, description: &str) -> Self {
        ParamDecl {
            name: name.to_string(),
            default,
            description: description.to_string(),
            constraints: Vec::new(),
            read_only: false,
        }
    }

    /// A bool parameter.
    pub fn bool(name: &str, default: bool, description: &str) -> Self {
        Self::new(name, ParamValue::Bool(default), description)
    }

    /// An integer parameter.
    pub fn integer(name: &str, default: i64, description: &str) -> Self {
        Self::new(name, ParamValue::Integer(default), description)
    }

    /// A double parameter.
    pub fn double(name: &str, default: f64, description: &str) -> Self {
        Self::new(name, ParamValue::Double(default), description)
    }

    /// A string parameter.
    pub fn string(name: &str, default: &str, description: &str) -> Self {
        Self::new(name, ParamValue::String(default.to_string()), description)
    }

    /// A bool-array parameter.
    pub fn bool_array(name: &str, default: &[bool], description: &str) -> Self {
        Self::new(name, ParamValue::BoolArray(default.to_vec()), description)
    }

    /// An integer-array parameter.
    pub fn integer_array(name: &str, default: &[i64], description: &str) -> Self {
        Self::new(
            name,
            ParamValue::IntegerArray(default.to_vec()),
            description,
        )
    }

    /// A double-array parameter.
    pub fn double_array(name: &str, default: &[f64], description: &str) -> Self {
        Self::new(name, ParamValue::DoubleArray(default.to_vec()), description)
    }

    /// A string-array parameter.
    pub fn string_array(name: &str, default: &[&str], description: &str) -> Self {
        let v = default.iter().map(|s| s.to_string()).collect();
        Self::new(name, ParamValue::StringArray(v), description)
    }

    /// The declared type.
    pub fn kind(&self) -> ParamType {
        self.default.kind()
    }

    /// Adds an inclusive double range (for double and double-array parameters).
    pub fn range(self, min: f64, max: f64) -> Self {
        self.with(Constraint::DoubleRange { min, max })
    }

    /// Adds an inclusive integer range (for integer and integer-array parameters).
    pub fn int_range(self, min: i64, max: i64) -> Self {
        self.with(Constraint::IntegerRange { min, max })
    }

    /// Restricts a string (or each string-array element) to the given values.
    pub fn one_of(self, allowed: &[&str]) -> Self {
        self.with(Constraint::OneOf(
            allowed.iter().map(|s| s.to_string()).collect(),
        ))
    }

    /// Bounds an array's length (inclusive; `usize::MAX` for no upper bound).
    pub fn array_len(self, min: usize, max: usize) -> Self {
        self.with(Constraint::ArrayLen { min, max })
    }

    /// Requires strictly increasing array elements.
    pub fn increasing(self) -> Self {
        self.with(Constraint::Increasing)
    }

    /// Adds a custom check.
    pub fn check(self, what: &str, check: fn(&ParamValue) -> Result<(), String>) -> Self {
        self.with(Constraint::Custom {
            what: what.to_string(),
            check,
        })
    }

    /// Adds any constraint.
    pub fn with(mut self, c: Constraint) -> Self {
        self.constraints.push(c);
        self
    }

    /// Marks the parameter read-only (settable only at start-up).
    pub fn read_only(mut self) -> Self {
        self.read_only = true;
        self
    }

    /// Checks a value of the declared type against all constraints; the first failure.
    pub fn check_value(&self, v: &ParamValue) -> Result<(), String> {
        self.constraints.iter().try_for_each(|c| c.check(v))
    }

    /// Converts `v` to the declared type (see [`ParamValue::convert_to`]) and checks the
    /// constraints. Errors are phrased "expected a double, got the string \"x\"".
    pub fn accept(&self, v: &ParamValue) -> Result<ParamValue, String> {
        let want = self.kind();
        let Some(converted) = v.convert_to(want) else {
            let mut msg = format!("expected {}, got {}", want.with_article(), v.describe());
            if let (ParamType::Bool, ParamValue::String(s)) = (want, v) {
                if matches!(
                    s.to_ascii_lowercase().as_str(),
                    "yes" | "no" | "on" | "off" | "y" | "n"
                ) {
                    msg.push_str(" (YAML 1.2 bools are true and false)");
                }
            }
            if let (
                ParamType::String,
                ParamValue::Bool(_) | ParamValue::Integer(_) | ParamValue::Double(_),
            ) = (want, v)
            {
                msg.push_str(" (quote it to make it a string)");
            }
            return Err(msg);
        };
        self.check_value(&converted)?;
        Ok(converted)
    }
}
