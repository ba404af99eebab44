//! The files an export writes beside the .glb, gathered while the document is built.

use crate::fs::output_set;

/// The files an export writes beside the .glb.
#[derive(Default)]
pub(super) struct Files {
    /// (name, bytes) of every sidecar, written with the .glb as one set.
    pub sidecars: Vec<output_set::Sidecar>,
    /// The names of the HDR pages, then (once the pages are done) of the direction pages, the
    /// sky map and the irradiance volumes: [`ExportReport::files`](super::ExportReport::files) after the .glb.
    pub hdr: Vec<String>,
    /// The names of the direction pages, while the pages are encoded.
    pub direction: Vec<String>,
}
