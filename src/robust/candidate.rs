//! What a design point runs: a profile through the bench's inverse (ZPETC, …), or a
//! final-state-control input of `N` steps (the NSS benchmark's method), so that one search
//! compares both on the same members and limits.

use crate::{inverse::final_state::FscMethod, seek::Profile};

/// A design point's seek, at its sweep value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Candidate {
    /// The profile `yd` at the sweep value's `td` (or `Tm`), through the inverse of
    /// either architecture.
    Profile(Profile),
    /// A final-state input of `N` steps, `N` the sweep value in samples: `u_ff` the
    /// input, `r` the nominal model's response to it (the PI architecture with `yd` the
    /// nominal's output, so the loop sees no error on the nominal plant).
    FinalState(FscMethod),
}

impl Candidate {
    /// Name as printed: the profile's (`bang-bang * ZV 5000 Hz ζ 0.1`), or the method's
    /// (`fsc-robust`).
    pub fn name(&self) -> String {
        match self {
            Candidate::Profile(p) => p.name(),
            Candidate::FinalState(m) => m.key().to_string(),
        }
    }

    /// The name and shorter forms of it, longest first ([`Profile::names`]).
    pub fn names(&self) -> [String; 3] {
        match self {
            Candidate::Profile(p) => p.names(),
            Candidate::FinalState(m) => std::array::from_fn(|_| m.key().to_string()),
        }
    }

    /// The family a design varies the parameter of: the profile's, or the method (its
    /// parameter is `N`).
    pub fn family(&self) -> String {
        match self {
            Candidate::Profile(p) => p.family(),
            Candidate::FinalState(m) => m.key().to_string(),
        }
    }

    /// The profile, for a profile's point.
    pub fn profile(&self) -> Option<Profile> {
        match self {
            Candidate::Profile(p) => Some(*p),
            Candidate::FinalState(_) => None,
        }
    }

    /// The final-state method, for a final-state point.
    pub fn final_state(&self) -> Option<FscMethod> {
        match self {
            Candidate::Profile(_) => None,
            Candidate::FinalState(m) => Some(*m),
        }
    }
}

impl From<Profile> for Candidate {
    fn from(p: Profile) -> Self {
        Candidate::Profile(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_candidate_reads_as_its_profile_or_its_method() {
        let p = Candidate::from(Profile::BANG_BANG);
        assert_eq!(p.name(), "bang-bang");
        assert_eq!(p.profile(), Some(Profile::BANG_BANG));
        assert_eq!(p.final_state(), None);
        let f = Candidate::FinalState(FscMethod::Robust);
        assert_eq!(
            (f.name(), f.family()),
            ("fsc-robust".into(), "fsc-robust".into())
        );
        assert_eq!(f.names()[2], "fsc-robust");
        assert_eq!(
            (f.profile(), f.final_state()),
            (None, Some(FscMethod::Robust))
        );
    }
}
