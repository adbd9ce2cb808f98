//! The checkpoints a command was given (`--model`, `--fnet`), loaded once.

use crate::Error;
use pong_agents::{AgentInputs, Checkpoint};
use std::path::Path;

/// The value network and the fail-state network an agent may read, with their paths.
#[derive(Clone, Debug, Default)]
pub struct Models {
    model: Option<(String, Checkpoint)>,
    fnet: Option<(String, Checkpoint)>,
}

impl Models {
    /// Loads the checkpoints at `model` and `fnet` (either may be absent).
    pub fn load(model: Option<&Path>, fnet: Option<&Path>) -> Result<Self, Error> {
        let load = |path: Option<&Path>| -> Result<_, Error> {
            path.map(|p| Ok((p.display().to_string(), Checkpoint::load(p)?)))
                .transpose()
        };
        Ok(Models {
            model: load(model)?,
            fnet: load(fnet)?,
        })
    }

    /// What an agent factory takes.
    pub fn inputs(&self) -> AgentInputs<'_> {
        AgentInputs {
            model: self.model.as_ref().map(|(p, c)| (p.as_str(), c)),
            fnet: self.fnet.as_ref().map(|(p, c)| (p.as_str(), c)),
        }
    }
}
