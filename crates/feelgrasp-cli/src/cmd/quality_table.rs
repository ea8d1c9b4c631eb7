//! The readable table of `feelgrasp quality`.

use std::io::Write;

use feelgrasp::closure::Verdict;
use feelgrasp::GraspAnalysis;

fn verdict(v: Option<Verdict>) -> &'static str {
    match v {
        Some(Verdict::Yes) => "yes",
        Some(Verdict::No) => "no",
        Some(Verdict::Unknown) => "unknown (solver did not finish)",
        None => "-",
    }
}

fn number(v: Option<Option<f64>>, bounds: Option<[f64; 2]>) -> String {
    match (v, bounds) {
        (Some(Some(x)), _) => format!("{x:.6}"),
        (Some(None), Some([lo, hi])) => format!("between {lo:.6} and {hi:.6} (stopped, see notes)"),
        (Some(None), None) => "not computed (see notes)".into(),
        (None, _) => "-".into(),
    }
}

/// Prints `r` as a short table.
pub fn print_table(out: &mut impl Write, r: &GraspAnalysis, title: &str) -> std::io::Result<()> {
    writeln!(out, "{title}")?;
    writeln!(
        out,
        "  {} contacts, {} fingers, mu {}, {} cone edges, centre ({}, {}, {}), L {}",
        r.contacts.len(),
        r.model,
        r.mu,
        r.edges,
        r.center[0],
        r.center[1],
        r.center[2],
        r.torque_scale
    )?;
    writeln!(
        out,
        "screw analysis (frictionless line screws, paper eqs. 1-4)"
    )?;
    if let Some(None) = &r.contrary_pairs {
        writeln!(out, "  contrary pairs          too many contacts to list")?;
    }
    if let Some(Some(pairs)) = &r.contrary_pairs {
        let list: Vec<String> = pairs
            .iter()
            .map(|p| format!("{}-{}", p[0] + 1, p[1] + 1))
            .collect();
        let shown = if list.is_empty() {
            "none".to_string()
        } else {
            list.join(" ")
        };
        writeln!(out, "  contrary pairs          {shown}")?;
    }
    if let Some(m) = r.mutually_contrary {
        writeln!(
            out,
            "  mutually contrary (4)   {}",
            if m { "yes" } else { "no" }
        )?;
    }
    writeln!(out, "  strict equilibrium      {}", verdict(r.equilibrium))?;
    if let Some(b) = &r.reciprocal_twist_basis {
        writeln!(out, "  reciprocal twists       {} independent", b.len())?;
    }
    if let Some(rel) = &r.twist_relations {
        let list: Vec<String> = rel
            .iter()
            .map(|x| format!("{x:?}").to_lowercase())
            .collect();
        writeln!(out, "  given twist, per contact {}", list.join(" "))?;
    }
    if let Some(rays) = &r.repelling_rays {
        match rays {
            Some(rays) => writeln!(out, "  repelling rays          {}", rays.len())?,
            None => writeln!(
                out,
                "  repelling rays          too many contacts to enumerate"
            )?,
        }
    }
    writeln!(out, "closure")?;
    if let Some(rank) = r.rank {
        writeln!(out, "  rank                    {rank}")?;
    }
    writeln!(out, "  form closure            {}", verdict(r.form_closure))?;
    writeln!(
        out,
        "  force closure           {}",
        verdict(r.force_closure)
    )?;
    writeln!(
        out,
        "  force closure (exact)   {}",
        verdict(r.force_closure_exact)
    )?;
    if let Some(plane) = &r.contact_plane {
        writeln!(out, "  contact plane           {}", contact_plane(plane))?;
    }
    writeln!(out, "quality")?;
    let eps_l1 = number(r.epsilon_l1, r.epsilon_l1_bounds);
    let eps_linf = number(r.epsilon_linf, r.epsilon_linf_bounds);
    writeln!(out, "  epsilon L1              {eps_l1}")?;
    writeln!(out, "  epsilon Linf            {eps_linf}")?;
    let volume = number(r.volume_l1, r.volume_l1_bounds);
    writeln!(out, "  volume L1               {volume}")?;
    if let Some(s) = r.sigma_min {
        writeln!(out, "  sigma_min(G)            {s:.6}")?;
    }
    for e in &r.errors {
        writeln!(out, "  note: {e}")?;
    }
    Ok(())
}

/// The contact-plane test in words.
fn contact_plane(t: &feelgrasp::closure::ThreeContact) -> String {
    use feelgrasp::closure::ThreeContact;
    match t {
        ThreeContact::Closed { margin } => format!("closed (margin {margin:.4})"),
        ThreeContact::PlaneMissesCone { contact } => {
            format!("misses the friction cone of contact {contact}: not closed")
        }
        ThreeContact::NoInternalForce => "no squeeze fits all three cones: not closed".to_string(),
        ThreeContact::Undecided => "too near the boundary to call (6-D test decides)".to_string(),
    }
}
