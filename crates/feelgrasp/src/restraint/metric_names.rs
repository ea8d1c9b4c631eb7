//! The names of the restraint analysis's figures, as `feelgrasp quality
//! --metrics`, the JSON service's `quality` request and the Python
//! package's `metrics=` take them: which parts of an [`AnalysisOptions`]
//! to compute.
//!
//! ```
//! use feelgrasp::restraint::metric_names::{options, UnknownMetric};
//! let o = options(["rank", "sigma"]).unwrap();
//! assert!(o.rank && o.sigma && !o.screw);
//! let e = options(["rank", "nope"]).unwrap_err();
//! assert_eq!(e, UnknownMetric { index: 1, name: "nope".into() });
//! ```

use crate::AnalysisOptions;

/// Every name, in the order the messages list them.
pub const ALL: &str = "screw, rank, form_closure, force_closure, force_closure_exact, contact_plane, epsilon_l1, epsilon_linf, volume_l1, sigma";

/// A name that is none of [`ALL`], and its place in the list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownMetric {
    pub index: usize,
    pub name: String,
}

/// The options that compute exactly the figures `names` names (each
/// exactly as given: trim them first if need be).
pub fn options<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<AnalysisOptions, UnknownMetric> {
    let mut o = AnalysisOptions::none();
    for (index, name) in names.into_iter().enumerate() {
        match name {
            "screw" => o.screw = true,
            "rank" => o.rank = true,
            "form_closure" => o.form_closure = true,
            "force_closure" => o.force_closure = true,
            "force_closure_exact" => o.exact_cone = true,
            "contact_plane" => o.contact_plane = true,
            "epsilon_l1" => o.epsilon_l1 = true,
            "epsilon_linf" => o.epsilon_linf = true,
            "volume_l1" => o.volume_l1 = true,
            "sigma" => o.sigma = true,
            other => {
                return Err(UnknownMetric {
                    index,
                    name: other.to_string(),
                })
            }
        }
    }
    Ok(o)
}
