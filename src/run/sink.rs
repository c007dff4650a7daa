//! Outputs made frame by frame beside `report.json` (the page, the
//! annotated log): what they are given of each frame ([`FrameDetail`]) and
//! what they implement ([`FrameSink`], [`FramePrep`]).

use super::report::{FrameRecord, WrittenReport};
use crate::record;

/// What a frame showed, beside its record, for outputs that draw it (the
/// HTML report's thumbnails, the annotated MCAP). Given to each
/// [`FrameSink`] in log order; a field is `None` where the frame did not
/// get that far (a frame skipped for its pose has only its message).
#[derive(Debug, Clone, Default)]
pub struct FrameDetail {
    /// The image message as it was logged (raw or compressed).
    pub message: Option<record::RawMessage>,
    /// The frame, decoded.
    pub frame: Option<image::RgbImage>,
    /// The model view at the pose used (the refined one when refinement ran).
    pub(crate) model_lines: Option<crate::view::ModelView>,
    pub(crate) floor_region: Option<crate::view::floor::FloorRegion>,
    /// Every image line with its fate, the obstacles and the avoidance.
    pub detections: Option<crate::detect::Detections>,
}

/// An output made frame by frame beside `report.json`.
///
/// Its frames come to one writer thread, in log order. What of its work on
/// a frame does not depend on the frames before (drawing, encoding) can
/// run on the worker threads instead, in any order, through a
/// [`FramePrep`] ([`FrameSink::preparer`]): the writer then hands the
/// result to [`FrameSink::frame_prepared`].
pub trait FrameSink: Send {
    /// One frame, in log order. A sink implements this, or
    /// [`preparer`](FrameSink::preparer) and
    /// [`frame_prepared`](FrameSink::frame_prepared): by default the
    /// preparer's work is done here, then handed to `frame_prepared`.
    fn frame(&mut self, record: &FrameRecord, detail: &FrameDetail) -> std::io::Result<()> {
        match self.preparer() {
            Some(p) => {
                let made = p.prepare(record, detail);
                self.frame_prepared(record, detail, made)
            }
            None => Ok(()),
        }
    }
    /// The run is over and `report` (report.json) is written: write the
    /// output, whole or not at all, from what the run holds of the report.
    fn finish(self: Box<Self>, report: &WrittenReport) -> std::io::Result<()>;
    /// The part of the work the workers do on each frame; `None` (the
    /// default): all of it is done in [`FrameSink::frame`].
    fn preparer(&self) -> Option<std::sync::Arc<dyn FramePrep>> {
        None
    }
    /// One frame, in log order, with what the [`preparer`](FrameSink::preparer)
    /// made of it. When every sink of a run has a preparer, `detail` holds
    /// the frame's message only (the decoded frame is not kept for the
    /// writer).
    fn frame_prepared(
        &mut self,
        record: &FrameRecord,
        detail: &FrameDetail,
        prepared: Prepared,
    ) -> std::io::Result<()> {
        let _ = prepared;
        self.frame(record, detail)
    }
}

/// What a [`FramePrep`] made of a frame, for its sink.
pub type Prepared = Box<dyn std::any::Any + Send>;

/// A sink's work on one frame on a worker thread: called for every frame,
/// in no particular order, possibly at once on several threads, with the
/// frame's record and its whole detail.
pub trait FramePrep: Send + Sync {
    /// Make what the sink needs of one frame (drawn images, encoded messages), on the worker thread
    /// that processed it.
    fn prepare(&self, record: &FrameRecord, detail: &FrameDetail) -> Prepared;
}

/// What a sink's own [`FramePrep`] made of a frame, as the `T` it makes
/// (an error if something else was handed to the sink: a bug).
pub(super) fn prepared_as<T: 'static>(prepared: Prepared, sink: &str) -> std::io::Result<T> {
    match prepared.downcast::<T>() {
        Ok(made) => Ok(*made),
        Err(_) => Err(std::io::Error::other(format!(
            "{sink}: a frame's work was not made by the sink's own preparer"
        ))),
    }
}
