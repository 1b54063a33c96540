//! `--members`: which family members Figs. 4a and 4b draw besides the refined best, checked
//! against the family before the run, and their roles and legend labels.

use anyhow::Result;
use steerfeel::{ExperimentResult, Member};

use super::Role;
use crate::BadInput;

/// The family members drawn in Figs. 4a and 4b when `--members` is not given (as in the paper).
pub const DEFAULT_MEMBERS: [usize; 3] = [0, 8, 11];

/// The family members to draw in Figs. 4a and 4b, by index into the family.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemberChoice {
    /// Indices into [`ExperimentResult::family`] (grid order), in legend order.
    pub indices: Vec<usize>,
}

/// A member as drawn: what it stands for, its legend label and the member itself.
#[derive(Debug, Clone, Copy)]
pub struct Drawn<'r> {
    /// [`Role::Member`] `(n)` for the `n`-th chosen member, [`Role::Best`] for the refined best.
    pub role: Role,
    /// The grid index of a chosen member; `None` for the refined best.
    pub index: Option<usize>,
    /// The member.
    pub member: &'r Member,
}

impl Drawn<'_> {
    /// The legend text: the grid index (or "refined best") and the amplitude.
    pub fn label(&self) -> String {
        match self.index {
            Some(j) => format!("HWA, j = {j}, A = {:.4} N m", self.member.amplitude),
            None => format!("HWA, refined best, A = {:.4} N m", self.member.amplitude),
        }
    }
}

impl MemberChoice {
    /// The choice from `--members` (checked against the family size), or the paper's 0, 8, 11,
    /// keeping only those the family has.
    pub fn new(requested: Option<&[usize]>, family_size: usize) -> Result<Self> {
        let indices = match requested {
            Some(r) => {
                if let Some(bad) = r.iter().find(|&&i| i >= family_size) {
                    return Err(BadInput(format!(
                        "--members {bad}: the family has {family_size} members (indices 0 to {})",
                        family_size.saturating_sub(1)
                    ))
                    .into());
                }
                r.to_vec()
            }
            None => DEFAULT_MEMBERS.iter().copied().filter(|&i| i < family_size).collect(),
        };
        Ok(Self { indices })
    }

    /// The chosen members, in order, followed by the refined best.
    pub fn drawn<'r>(&self, r: &'r ExperimentResult) -> Vec<Drawn<'r>> {
        self.indices
            .iter()
            .enumerate()
            .map(|(n, &j)| Drawn {
                role: Role::Member(n),
                index: Some(j),
                member: &r.family[j],
            })
            .chain(std::iter::once(Drawn {
                role: Role::Best,
                index: None,
                member: &r.best,
            }))
            .collect()
    }

    /// The chosen indices as text for captions: `0, 8, 11`, or `(none)`.
    pub fn describe(&self) -> String {
        if self.indices.is_empty() {
            "(none)".to_string()
        } else {
            let v: Vec<String> = self.indices.iter().map(|i| i.to_string()).collect();
            v.join(", ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn member_choice_checks_indices_and_defaults_to_the_papers() {
        assert_eq!(MemberChoice::new(None, 13).unwrap().indices, vec![0, 8, 11]);
        assert_eq!(MemberChoice::new(None, 9).unwrap().indices, vec![0, 8]);
        assert_eq!(MemberChoice::new(Some(&[4, 1]), 5).unwrap().indices, vec![4, 1]);
        let err = MemberChoice::new(Some(&[1, 5]), 5).unwrap_err();
        assert!(err.downcast_ref::<BadInput>().is_some(), "{err}");
        assert!(err.to_string().starts_with("--members 5:"), "{err}");
    }

    #[test]
    fn drawn_members_are_the_chosen_then_the_best_with_their_grid_indices() {
        let r = crate::testing::experiment();
        let drawn = MemberChoice::new(Some(&[3, 0]), r.family.len()).unwrap().drawn(r);
        let roles: Vec<Role> = drawn.iter().map(|d| d.role).collect();
        assert_eq!(roles, [Role::Member(0), Role::Member(1), Role::Best]);
        assert_eq!(drawn[0].member, &r.family[3]);
        assert_eq!(drawn[1].member, &r.family[0]);
        assert_eq!(drawn[2].member, &r.best);
        assert_eq!(
            drawn[0].label(),
            format!("HWA, j = 3, A = {:.4} N m", r.family[3].amplitude)
        );
        assert_eq!(
            drawn[2].label(),
            format!("HWA, refined best, A = {:.4} N m", r.best.amplitude)
        );
    }

    #[test]
    fn describe_lists_the_indices() {
        assert_eq!(
            MemberChoice {
                indices: vec![0, 8, 11]
            }
            .describe(),
            "0, 8, 11"
        );
        assert_eq!(MemberChoice { indices: vec![] }.describe(), "(none)");
    }
}
