//! `[[outlet]]`: a region whose particles are removed and counted (a hopper's discharge).

use super::keys::Tbl;
use super::region::Region;
use crate::scene::SceneError;

/// `grains help scene`: this table's keys.
pub(crate) const HELP: &str = r#"[[outlet]]              particles whose centre enters the region are removed and counted (stats.csv:
                        removed, removed_mass; run.log: per outlet); their contacts are simply dropped.
  region*               –        { shape = "box" | "cylinder" | "stl", ... } as for [[fill]].
  name                  –        name in run.log (default outletN).
  every                 –        steps between checks (default 10): a particle leaves at most this late.
"#;

/// A checked outlet.
#[derive(Debug, Clone, PartialEq)]
pub struct Outlet {
    /// Name in messages and in `stats.csv` (default outletN).
    pub name: String,
    /// Particles whose centre enters this region are removed (their contacts are simply dropped).
    pub region: Region,
    /// Steps between checks (a removed particle is at most this many steps late).
    pub every: u64,
}

pub(crate) fn check(t: &Tbl, i: usize) -> Result<Outlet, SceneError> {
    t.allow(&["name", "region", "every"], "[[outlet]]")?;
    let region = Region::parse(
        &t.sub("region")?.ok_or_else(|| t.err("", "[[outlet]] needs `region = { shape = ..., ... }`"))?,
        true,
    )?;
    let every = t.uint("every")?.unwrap_or(10);
    if every == 0 {
        return Err(t.err("every", "every must be an integer ≥ 1 (steps between checks)"));
    }
    Ok(Outlet { name: t.string("name")?.map(str::to_string).unwrap_or_else(|| format!("outlet{i}")), region, every })
}
