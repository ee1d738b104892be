//! One error type for everything a user can cause or meet: each variant
//! prints as one sentence that names the problem.

use std::fmt;
use std::path::{Path, PathBuf};

use ash::vk;

#[derive(Debug)]
pub enum Error {
    /// A file could not be opened, read or written.
    Io { path: PathBuf, action: &'static str, source: std::io::Error },
    /// A fiber file whose content is not what its format requires.
    Format { path: PathBuf, problem: String },
    /// A volume that is not a NIfTI file, or not one that can be sliced.
    Volume { path: PathBuf, problem: String },
    /// A file that parsed but holds no fibers.
    NoFibers { path: PathBuf },
    /// A file whose data would pass the loading budget (fibers::budget).
    TooLarge { path: PathBuf, problem: String },
    /// Standard output was closed (a pipe whose reader ended): the run ends quietly.
    ClosedOutput,
    /// `--scalar NAME` named a scalar the file does not have.
    UnknownScalar { name: String, available: Vec<String> },
    /// A flag or combination of flags that cannot be honoured.
    Usage(String),
    /// No Vulkan loader, driver or suitable device.
    NoDevice(String),
    /// Shaders that do not compile, or disagree with their interfaces.
    Shader(String),
    /// A Vulkan call failed.
    Vulkan { call: &'static str, result: vk::Result },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn format(path: &Path, problem: impl Into<String>) -> Self {
        Error::Format { path: path.to_path_buf(), problem: problem.into() }
    }

    pub fn volume(path: &Path, problem: impl Into<String>) -> Self {
        Error::Volume { path: path.to_path_buf(), problem: problem.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, action, source } => write!(f, "could not {action} {}: {source}", path.display()),
            Error::Format { path, problem } => {
                write!(f, "{} is not a valid fiber file: {problem}", path.display())
            }
            Error::Volume { path, problem } => {
                write!(f, "{} is not a volume that can be drawn: {problem}", path.display())
            }
            Error::NoFibers { path } => write!(f, "{} holds no fibers", path.display()),
            Error::TooLarge { path, problem } => write!(f, "{} is too large to load: {problem}", path.display()),
            Error::ClosedOutput => write!(f, "standard output was closed"),
            Error::UnknownScalar { name, available } if available.is_empty() => {
                write!(f, "the file has no scalar named {name:?} (it has no scalars)")
            }
            Error::UnknownScalar { name, available } => {
                write!(f, "the file has no scalar named {name:?} (it has: {})", available.join(", "))
            }
            Error::Usage(msg) => write!(f, "{msg}"),
            Error::NoDevice(msg) | Error::Shader(msg) => write!(f, "{msg}"),
            Error::Vulkan { call, result } => {
                write!(f, "the Vulkan call {call} failed with {result:?}")
            }
        }
    }
}

impl std::error::Error for Error {}

/// Attaches the name of the failing Vulkan call to a raw `vk::Result`.
pub trait VkContext<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call, result })
    }
}
