//! Parameters declared once: a node's parameters as a table of fields, each a
//! declaration (key, type, default, range, description with its source) and the place
//! in the node's configuration its value goes. The declarations the node publishes
//! (`ros2 param list`, `describe`) and the conversion of resolved values into the
//! configuration both follow from the one table, so a key is written once.
//!
//! ```
//! use acf_common::params::*;
//! #[derive(Clone, Default)]
//! struct Cfg { blades: usize, lock_number: f64, precone: f64 }
//!
//! let mut t = Table::new(Cfg { blades: 4, lock_number: 5.5, precone: 0.0 });
//! t.count("rotor.blades", |c| &mut c.blades, "number of blades n_b").int_range(1, 8);
//! t.double("rotor.lock_number", |c| &mut c.lock_number, "Lock number gamma").range(0.5, 30.0);
//! t.degrees("rotor.precone_deg", |c| &mut c.precone, "precone, deg");
//! let decls = t.declarations();
//! assert_eq!(decls[1].default, ParamValue::Double(5.5));
//!
//! let file = ParamsFile::parse_str("n:\n  ros__parameters:\n    rotor: { precone_deg: 2.0 }\n",
//!     std::path::Path::new("case.yaml")).unwrap();
//! let p = resolve(&decls, &collect_entries(&[file], &[], "/n"), "n").unwrap();
//! let c = t.apply(&p).unwrap();
//! assert_eq!(c.precone, 2f64.to_radians());
//! ```

use super::decl::{Constraint, ParamDecl};
use super::error::ParamError;
use super::resolve::Resolved;
use super::value::ParamValue;

/// A Rust value a parameter field holds, with its ROS 2 parameter form.
pub trait FieldValue: Sized {
    /// The parameter value of `self`.
    fn to_param(&self) -> ParamValue;
    /// The field value of a resolved parameter of the declared type, or why not.
    fn from_param(v: &ParamValue) -> Result<Self, String>;
}

fn wrong(v: &ParamValue) -> String {
    format!("a {} cannot be read here (a bug in the node)", v.kind())
}

macro_rules! field_value {
    ($t:ty, $variant:ident, |$s:ident| $to:expr, |$v:ident| $from:expr) => {
        impl FieldValue for $t {
            fn to_param(&self) -> ParamValue {
                let $s = self;
                ParamValue::$variant($to)
            }
            fn from_param(p: &ParamValue) -> Result<Self, String> {
                match p {
                    ParamValue::$variant($v) => $from,
                    other => Err(wrong(other)),
                }
            }
        }
    };
}

field_value!(f64, Double, |s| *s, |v| Ok(*v));
field_value!(bool, Bool, |s| *s, |v| Ok(*v));
field_value!(i64, Integer, |s| *s, |v| Ok(*v));
field_value!(String, String, |s| s.clone(), |v| Ok(v.clone()));
field_value!(Vec<f64>, DoubleArray, |s| s.clone(), |v| Ok(v.clone()));
field_value!(Vec<i64>, IntegerArray, |s| s.clone(), |v| Ok(v.clone()));
field_value!(usize, Integer, |s| *s as i64, |v| usize::try_from(*v)
    .map_err(|_| format!("expected a non-negative integer, got {v}")));

/// How one field's resolved value is written into the configuration.
type Setter<C> = Box<dyn Fn(&mut C, &ParamValue) -> Result<(), String> + Send + Sync>;

/// One parameter: its declaration and its place in the configuration `C`.
pub struct Field<C> {
    /// The declaration; its default is the field's value in the table's default
    /// configuration.
    pub decl: ParamDecl,
    set: Setter<C>,
}

impl<C> Field<C> {
    /// Adds a constraint.
    pub fn with(&mut self, c: Constraint) -> &mut Self {
        self.decl.constraints.push(c);
        self
    }

    /// Inclusive double range (doubles and double arrays).
    pub fn range(&mut self, min: f64, max: f64) -> &mut Self {
        self.with(Constraint::DoubleRange { min, max })
    }

    /// Inclusive integer range (integers and integer arrays).
    pub fn int_range(&mut self, min: i64, max: i64) -> &mut Self {
        self.with(Constraint::IntegerRange { min, max })
    }

    /// Bounds on an array's length, inclusive.
    pub fn array_len(&mut self, min: usize, max: usize) -> &mut Self {
        self.with(Constraint::ArrayLen { min, max })
    }

    /// A custom check; `what` says what it demands.
    pub fn check(&mut self, what: &str, check: fn(&ParamValue) -> Result<(), String>) -> &mut Self {
        self.with(Constraint::Custom {
            what: what.to_string(),
            check,
        })
    }

    /// Settable only at start-up.
    pub fn read_only(&mut self) -> &mut Self {
        self.decl.read_only = true;
        self
    }
}

/// A node's parameters: fields in declaration order over a default configuration.
pub struct Table<C> {
    default: C,
    fields: Vec<Field<C>>,
}

impl<C: Clone + 'static> Table<C> {
    /// An empty table over `default`, the configuration the defaults are read from and
    /// every conversion starts from.
    pub fn new(default: C) -> Self {
        Table {
            default,
            fields: Vec::new(),
        }
    }

    /// A field whose parameter value is `get` of the configuration and which `set`
    /// writes back; the most general form, for values that need a conversion.
    pub fn map<T: FieldValue + 'static>(
        &mut self,
        name: &str,
        get: impl Fn(&C) -> T,
        set: impl Fn(&mut C, T) + Send + Sync + 'static,
        description: &str,
    ) -> &mut Field<C> {
        let decl = ParamDecl::new(name, get(&self.default).to_param(), description);
        self.fields.push(Field {
            decl,
            set: Box::new(move |c, v| {
                set(c, T::from_param(v)?);
                Ok(())
            }),
        });
        self.fields.last_mut().expect("just pushed")
    }

    /// A field held as is (f64, bool, i64, usize, String, Vec<f64>, Vec<i64>).
    pub fn value<T: FieldValue + Clone + 'static>(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut T,
        description: &str,
    ) -> &mut Field<C> {
        let mut d = self.default.clone();
        let default = at(&mut d).clone();
        self.map(
            name,
            move |_| default.clone(),
            move |c, v| *at(c) = v,
            description,
        )
    }

    /// A double field.
    pub fn double(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut f64,
        description: &str,
    ) -> &mut Field<C> {
        self.value(name, at, description)
    }

    /// A count or index: an integer parameter held as usize.
    pub fn count(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut usize,
        description: &str,
    ) -> &mut Field<C> {
        self.value(name, at, description)
    }

    /// A bool field.
    pub fn flag(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut bool,
        description: &str,
    ) -> &mut Field<C> {
        self.value(name, at, description)
    }

    /// An angle held in rad, given in deg.
    pub fn degrees(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut f64,
        description: &str,
    ) -> &mut Field<C> {
        let mut d = self.default.clone();
        let default = at(&mut d).to_degrees();
        self.map(
            name,
            move |_| default,
            move |c, v: f64| *at(c) = v.to_radians(),
            description,
        )
    }

    /// One of a set of named values: a string parameter restricted to `names`, the
    /// first of each pair, which is the only place those strings are written.
    pub fn choice<E: Clone + PartialEq + Send + Sync + 'static>(
        &mut self,
        name: &str,
        at: fn(&mut C) -> &mut E,
        names: &'static [(&'static str, E)],
        description: &str,
    ) -> &mut Field<C> {
        let mut d = self.default.clone();
        let default = at(&mut d).clone();
        let label = names
            .iter()
            .find(|(_, e)| *e == default)
            .map(|(n, _)| n.to_string())
            .unwrap_or_default();
        let allowed = names.iter().map(|(n, _)| n.to_string()).collect();
        self.map(
            name,
            move |_| label.clone(),
            move |c, v: String| {
                if let Some((_, e)) = names.iter().find(|(n, _)| *n == v) {
                    *at(c) = e.clone();
                }
            },
            description,
        )
        .with(Constraint::OneOf(allowed))
    }

    /// The declarations, in table order.
    pub fn declarations(&self) -> Vec<ParamDecl> {
        self.fields.iter().map(|f| f.decl.clone()).collect()
    }

    /// The configuration of resolved parameters: the default with every field set, in
    /// table order.
    pub fn apply(&self, p: &Resolved) -> Result<C, ParamError> {
        let mut c = self.default.clone();
        for f in &self.fields {
            let name = &f.decl.name;
            let v = p.get(name).ok_or_else(|| {
                ParamError::new("parameter was never declared (a bug in the node)")
                    .with_node(p.node())
                    .with_key(name)
            })?;
            (f.set)(&mut c, v)
                .map_err(|e| ParamError::new(e).with_node(p.node()).with_key(name))?;
        }
        Ok(c)
    }
}
