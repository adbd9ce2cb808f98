//! The checkpoints a command was given (`--model`, `--fnet`), loaded once.

use crate::Error;
use pong_agents::value::CnnFile;
use pong_agents::{AgentInputs, Checkpoint};
use std::path::Path;

/// The value network and the fail-state network an agent may read, with their paths; the
/// value network a net of features (a checkpoint) or of pixels (a CNN file).
#[derive(Clone, Debug, Default)]
pub struct Models {
    model: Option<(String, Checkpoint)>,
    pixels: Option<(String, CnnFile)>,
    fnet: Option<(String, Checkpoint)>,
}

impl Models {
    /// Loads the files at `model` (a checkpoint or a CNN file, as its header says) and `fnet`
    /// (either may be absent).
    pub fn load(model: Option<&Path>, fnet: Option<&Path>) -> Result<Self, Error> {
        let load = |path: Option<&Path>| -> Result<_, Error> {
            path.map(|p| Ok((p.display().to_string(), Checkpoint::load(p)?)))
                .transpose()
        };
        let pixels = model.filter(|p| CnnFile::is_one(p));
        Ok(Models {
            model: load(model.filter(|_| pixels.is_none()))?,
            pixels: pixels
                .map(|p| Ok::<_, Error>((p.display().to_string(), CnnFile::load(p)?)))
                .transpose()?,
            fnet: load(fnet)?,
        })
    }

    /// The pixel value net of `--model`, if it is one.
    pub fn pixels(&self) -> Option<&CnnFile> {
        self.pixels.as_ref().map(|(_, f)| f)
    }

    /// What an agent factory takes.
    pub fn inputs(&self) -> AgentInputs<'_> {
        AgentInputs {
            model: self.model.as_ref().map(|(p, c)| (p.as_str(), c)),
            pixels: self.pixels.as_ref().map(|(p, f)| (p.as_str(), f)),
            fnet: self.fnet.as_ref().map(|(p, c)| (p.as_str(), c)),
        }
    }
}
