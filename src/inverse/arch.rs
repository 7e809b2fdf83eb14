//! The two feedforward architectures, and one value per architecture.

use std::ops::{Index, IndexMut};

/// Feedforward architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Arch {
    /// Plant inverse: `u_ff = Po†·yd`, `r = q^(n+d)·yd`.
    Pi,
    /// Closed-loop inverse: `r = HCLo†·yd`, `u_ff = 0`.
    Cli,
}

impl Arch {
    /// Both architectures, PI first: the order of every table and file.
    pub const ALL: [Arch; 2] = [Arch::Pi, Arch::Cli];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Arch::Pi => "PI",
            Arch::Cli => "CLI",
        }
    }

    /// Lower-case name, as on the command line and in files.
    pub fn key(self) -> &'static str {
        match self {
            Arch::Pi => "pi",
            Arch::Cli => "cli",
        }
    }

    /// The architecture of a lower-case name.
    pub fn from_key(key: &str) -> Option<Arch> {
        Arch::ALL.into_iter().find(|a| a.key() == key)
    }

    fn slot(self) -> usize {
        match self {
            Arch::Pi => 0,
            Arch::Cli => 1,
        }
    }
}

/// One value per architecture, PI then CLI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct PerArch<T> {
    /// The plant-inverse value.
    pub pi: T,
    /// The closed-loop-inverse value.
    pub cli: T,
}

impl<T> PerArch<T> {
    /// From the two values.
    pub fn new(pi: T, cli: T) -> Self {
        Self { pi, cli }
    }

    /// Each value computed from its architecture.
    pub fn from_fn(mut f: impl FnMut(Arch) -> T) -> Self {
        let pi = f(Arch::Pi);
        let cli = f(Arch::Cli);
        Self { pi, cli }
    }

    /// Each value mapped.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> PerArch<U> {
        PerArch {
            pi: f(self.pi),
            cli: f(self.cli),
        }
    }

    /// Each value mapped, with its architecture.
    pub fn map_with<U>(self, mut f: impl FnMut(Arch, T) -> U) -> PerArch<U> {
        PerArch {
            pi: f(Arch::Pi, self.pi),
            cli: f(Arch::Cli, self.cli),
        }
    }

    /// References to the values.
    pub fn as_ref(&self) -> PerArch<&T> {
        PerArch {
            pi: &self.pi,
            cli: &self.cli,
        }
    }

    /// Mutable references to the values.
    pub fn as_mut(&mut self) -> PerArch<&mut T> {
        PerArch {
            pi: &mut self.pi,
            cli: &mut self.cli,
        }
    }

    /// `(arch, value)` pairs, PI first.
    pub fn iter(&self) -> impl Iterator<Item = (Arch, &T)> {
        [(Arch::Pi, &self.pi), (Arch::Cli, &self.cli)].into_iter()
    }

    /// The values, PI first.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        [&self.pi, &self.cli].into_iter()
    }

    /// The values, mutably, PI first.
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut T> {
        [&mut self.pi, &mut self.cli].into_iter()
    }

    /// The pairs of two per-architecture values.
    pub fn zip<U>(self, other: PerArch<U>) -> PerArch<(T, U)> {
        PerArch {
            pi: (self.pi, other.pi),
            cli: (self.cli, other.cli),
        }
    }
}

impl<T> IntoIterator for PerArch<T> {
    type Item = (Arch, T);
    type IntoIter = std::array::IntoIter<(Arch, T), 2>;

    fn into_iter(self) -> Self::IntoIter {
        [(Arch::Pi, self.pi), (Arch::Cli, self.cli)].into_iter()
    }
}

impl<T> Index<Arch> for PerArch<T> {
    type Output = T;

    fn index(&self, arch: Arch) -> &T {
        match arch.slot() {
            0 => &self.pi,
            _ => &self.cli,
        }
    }
}

impl<T> IndexMut<Arch> for PerArch<T> {
    fn index_mut(&mut self, arch: Arch) -> &mut T {
        match arch.slot() {
            0 => &mut self.pi,
            _ => &mut self.cli,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_map_and_order() {
        let mut v = PerArch::from_fn(Arch::key);
        assert_eq!(v[Arch::Pi], "pi");
        assert_eq!(v[Arch::Cli], "cli");
        v[Arch::Cli] = "x";
        assert_eq!(v.map(str::len), PerArch::new(2, 1));
        let order: Vec<Arch> = v.iter().map(|(a, _)| a).collect();
        assert_eq!(order, Arch::ALL);
        assert_eq!(Arch::from_key("cli"), Some(Arch::Cli));
        assert_eq!(Arch::from_key("CLI"), None);
    }
}
