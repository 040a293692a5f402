//! The design box of the outer loop: which variables are free ([`VarSet`]) and the box in
//! normalized coordinates ([`DesignSpace`], docs/model.md §2).

use std::str::FromStr;

use nalgebra::DVector;
use serde::Serialize;

use crate::model::{Constants, Design, DesignBox, DesignVar, DesignVector};

/// A non-empty set of free design variables, in the table's order. Serialized as on the command
/// line, e.g. `"d,pg,nu"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VarSet(Vec<DesignVar>);

impl Serialize for VarSet {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.label())
    }
}

impl std::fmt::Display for VarSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label())
    }
}

impl VarSet {
    /// Every variable of the design table.
    pub fn all() -> VarSet {
        VarSet(DesignVar::ALL.to_vec())
    }

    /// The paper's variables: every one `--design` requires (d, Pg, nu), the default of
    /// `--vars`.
    pub fn paper() -> VarSet {
        VarSet(DesignVar::ALL.into_iter().filter(|v| !v.optional()).collect())
    }

    /// [`VarSet::paper`] as written on the command line.
    pub fn paper_label() -> &'static str {
        static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        TEXT.get_or_init(|| VarSet::paper().label())
    }

    /// One variable alone.
    pub fn single(var: DesignVar) -> VarSet {
        VarSet(vec![var])
    }

    /// The free variables.
    pub fn vars(&self) -> &[DesignVar] {
        &self.0
    }

    /// As written on the command line, e.g. `d,pg,nu`.
    pub fn label(&self) -> String {
        self.0.iter().map(|v| v.name()).collect::<Vec<_>>().join(",")
    }
}

impl FromStr for VarSet {
    type Err = String;

    /// Parses every variable's name, comma-separated, or any non-empty subset, in any order, without repeats; each name
    /// exactly as written here (lower case, no spaces), so `D` and ` d` are refused.
    fn from_str(text: &str) -> Result<VarSet, String> {
        let names = || DesignVar::names(", ");
        let mut vars = Vec::new();
        for name in text.split(',') {
            let var = DesignVar::from_name(name).ok_or_else(|| {
                format!(
                    "unknown design variable `{}` (use {}, lower case, without spaces)",
                    crate::input::echo(name),
                    names()
                )
            })?;
            if vars.contains(&var) {
                return Err(format!("design variable `{name}` given twice"));
            }
            vars.push(var);
        }
        vars.sort();
        Ok(VarSet(vars))
    }
}

/// The design box of docs/model.md §2 restricted to the free variables, in normalized coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// Values of the held variables (and the base of the free ones).
    pub base: Design,
    /// Lower corner of the box.
    pub lower: Design,
    /// Upper corner of the box.
    pub upper: Design,
    /// The free variables.
    pub vars: VarSet,
}

impl DesignSpace {
    /// The default box of `constants` (each component's table factors of its base, the
    /// paper's 0.1–1.1) around its base design.
    pub fn new(constants: &Constants, vars: VarSet) -> DesignSpace {
        DesignSpace::with_box(constants.base_design(), constants.design_box(), vars)
    }

    /// The box `bounds` around `base`.
    pub fn with_box(base: Design, bounds: DesignBox, vars: VarSet) -> DesignSpace {
        DesignSpace { base, lower: bounds.lower, upper: bounds.upper, vars }
    }

    /// The box as a [`DesignBox`].
    pub fn bounds(&self) -> DesignBox {
        DesignBox { lower: self.lower, upper: self.upper }
    }

    /// Number of free variables.
    pub fn dim(&self) -> usize {
        self.vars.vars().len()
    }

    /// The design at normalized coordinates `u`, each clamped to [0, 1] (the projection).
    pub fn design(&self, u: &[f64]) -> Design {
        let mut x = self.base;
        for (&var, &ui) in self.vars.vars().iter().zip(u) {
            x[var] = self.lower[var] + ui.clamp(0.0, 1.0) * (self.upper[var] - self.lower[var]);
        }
        x
    }

    /// Normalized coordinates of `design`'s free variables.
    pub fn coords(&self, design: &Design) -> Vec<f64> {
        self.vars
            .vars()
            .iter()
            .map(|&v| (design[v] - self.lower[v]) / (self.upper[v] - self.lower[v]))
            .collect()
    }

    /// Width hi - lo of each free variable, for the chain rule to normalized coordinates.
    pub fn widths(&self) -> DVector<f64> {
        self.free(&(self.upper.0 - self.lower.0))
    }

    /// The free variables' components of `full` (a design, or a gradient over every design
    /// variable), in the order of the optimizers' parameters.
    pub fn free(&self, full: &DesignVector) -> DVector<f64> {
        DVector::from_iterator(self.dim(), self.vars.vars().iter().map(|v| full[v.index()]))
    }
}
