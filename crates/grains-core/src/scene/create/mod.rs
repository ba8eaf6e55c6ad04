//! Particles made by the scene rather than listed: `[[fill]]`, `[[read]]` and `[[pour]]`, and the size
//! distributions they draw from (stub: the tables parse to nothing yet).

use super::locate::Ctx;
use super::simulation::SimulationSettings;
use super::{Material, ParticleInit, SceneError, Wall};
use serde::Deserialize;

/// A `[[fill]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FillSpec {}

/// A `[[read]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ReadSpec {}

/// A `[[pour]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PourSpec {}

/// A checked insertion region (stub).
#[derive(Debug, Clone, PartialEq)]
pub struct Pour {}

/// Add the particles of `[[fill]]` and `[[read]]` tables to `particles`; returns the size report.
pub(crate) fn check_created(
    _ctx: &Ctx,
    _fills: &[FillSpec],
    _reads: &[ReadSpec],
    _materials: &[Material],
    _walls: &[Wall],
    _sim: &SimulationSettings,
    _particles: &mut ParticleInit,
) -> Result<String, SceneError> {
    Ok(String::new())
}

/// Check the `[[pour]]` tables.
pub(crate) fn check_pours(_ctx: &Ctx, _pours: &[PourSpec], _materials: &[Material]) -> Result<Vec<Pour>, SceneError> {
    Ok(Vec::new())
}
