//! A run's frames read for camera calibration (`camera calibrate`, and the
//! first pass of `run --check-camera` and `run --track-tilt`): the same
//! files, topics, pose sync, window, stride and parallel workers as a run
//! ((`run`'s reader)), each frame turned into a calibration
//! [`Observation`] (its image lines and logged pose) and handed to a
//! function of the caller's on the worker, instead of detection.
//!
//! Still images with their poses come in as an image list
//! ([`collect_images`]): a CSV file of `image,x,y,theta_deg` lines.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::calibrate::{Observation, observe};
use crate::frames::{FramedPose, PoseFrame};
use crate::pipeline::{LoadedScene, Setup};

use super::logs::{decode_frame, open_topics};
use super::spec::{Problem, Progress, RunError, RunSpec};

/// A frame that gave no observation, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedFrame {
    pub(crate) index: u64,
    /// The frame's name: its log and log time, or its image file.
    pub name: String,
    /// As a run's report says it: `no_pose`, `pose_gap`, `image`, ...
    pub code: String,
    /// Why, in words.
    pub reason: String,
}

/// What reading the frames gave.
#[derive(Debug, Clone)]
pub struct Collected<T> {
    /// What the caller's function made of each frame, in log order.
    pub frames: Vec<T>,
    /// The frames that gave none, and why, in log order.
    pub skipped: Vec<SkippedFrame>,
    /// Problems with the inputs (as a run lists them).
    pub problems: Vec<Problem>,
    /// False when stopped before the end.
    pub complete: bool,
}

/// The setup a calibration reads frames with: the scene's world and camera,
/// its thresholds, refinement on.
pub fn setup<'a>(scene: &'a LoadedScene, built: &'a crate::view::scene::Scene) -> Setup<'a> {
    scene.setup(built, crate::detect::IsolationMethod::MultiObject, true)
}

/// Read the frames of `spec` over `scene` and give each frame's
/// [`Observation`] to `per_frame` on a worker (`None` from it drops the
/// frame). The spec's shard is ignored: calibration reads every frame.
pub fn collect<T: Send>(
    spec: &RunSpec,
    scene: &LoadedScene,
    progress: &dyn Progress,
    stop: &AtomicBool,
    per_frame: &(dyn Fn(&Setup<'_>, Observation) -> Option<T> + Sync),
) -> Result<Collected<T>, RunError> {
    let spec = &RunSpec {
        shard: None,
        ..spec.clone()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs.unwrap_or(0))
        .build()
        .map_err(|e| RunError::Settings(format!("cannot start worker threads: {e}")))?;
    let (image_topic, pose_topic, logged_frames) = open_topics(spec)?;
    let built = scene.scene();
    let s = setup(scene, &built);
    progress.begin(logged_frames.div_ceil(spec.stride.max(1) as u64));
    // The reader streams the files into a bounded channel; the pool's
    // workers take frames from it as they come (memory holds a few frames
    // per worker, whatever the log's length); results are put back in log
    // order at the end (each is only an observation's lines).
    let in_flight_max = pool.current_num_threads() * super::spec::IN_FLIGHT_PER_THREAD;
    let (jobs_tx, jobs) = std::sync::mpsc::sync_channel::<super::stream::Job>(in_flight_max);
    let per_job = |job: super::stream::Job| -> (u64, Result<Option<T>, SkippedFrame>) {
        let index = job.index;
        let name = format!(
            "{}@{}",
            spec.mcaps[job.file].display(),
            job.message.log_time
        );
        let skip = |code: &str, reason: String| SkippedFrame {
            index,
            name: name.clone(),
            code: code.into(),
            reason,
        };
        let result = (|| {
            let pose = job.framed_pose(spec).map_err(|(c, r)| skip(c, r))?;
            let frame = decode_frame(&job.message, s.camera).map_err(|r| skip("image", r))?;
            let o = observe(&s, &frame, pose, index, name.clone(), job.message.log_time);
            Ok(per_frame(&s, o))
        })();
        progress.advance(1);
        (index, result)
    };
    let (read, mut results) = std::thread::scope(|scope| {
        let reader = scope.spawn(|| {
            super::stream::Reader::new(spec, &image_topic, &pose_topic, stop, jobs_tx).read_all()
        });
        let results: Vec<(u64, Result<Option<T>, SkippedFrame>)> =
            pool.install(|| jobs.into_iter().par_bridge().map(per_job).collect());
        (reader.join(), results)
    });
    results.sort_by_key(|(index, _)| *index);
    let mut frames = Vec::new();
    let mut skipped = Vec::new();
    for (_, r) in results {
        match r {
            Ok(Some(t)) => frames.push(t),
            Ok(None) => {}
            Err(s) => skipped.push(s),
        }
    }
    progress.end();
    let read = read.map_err(|_| RunError::Settings("the reading thread failed".into()))?;
    Ok(Collected {
        frames,
        skipped,
        problems: read.problems,
        complete: !stop.load(Ordering::Relaxed),
    })
}

/// Why an image list cannot be read.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ImageListError {
    /// The list cannot be read.
    #[error("cannot read the image list {file}: {source}")]
    #[diagnostic(code(calibrate::image_list))]
    Read {
        /// The list, as given.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A line of the list is not `image,x,y,theta_deg`.
    #[error("{file}:{line}: {message}")]
    #[diagnostic(
        code(calibrate::image_list_line),
        help(
            "each line is `image,x,y,theta_deg`: an image file (relative to the list) and its pose; blank lines, `#` comments and a header line are skipped"
        )
    )]
    Line {
        /// The list, as given.
        file: String,
        /// The line's number, from 1.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// The list names no image.
    #[error("the image list {file} names no image")]
    #[diagnostic(code(calibrate::image_list_empty))]
    Empty {
        /// The list, as given.
        file: String,
    },
}

/// Largest image list read, bytes (a million frames' lines).
const MAX_LIST_BYTES: u64 = 64 << 20;

/// One line of an image list.
#[derive(Debug, Clone, PartialEq)]
pub struct ListedImage {
    pub(crate) image: PathBuf,
    pub(crate) pose: FramedPose,
}

/// Read an image list: `image,x,y,theta_deg` a line, the image relative to
/// the list, the pose in `frame` (metres in the robot frame, the world's
/// units in the vision frame).
pub fn read_image_list(list: &Path, frame: PoseFrame) -> Result<Vec<ListedImage>, ImageListError> {
    let file = list.display().to_string();
    let bytes = crate::input::read_limited(list, MAX_LIST_BYTES).map_err(|source| {
        ImageListError::Read {
            file: file.clone(),
            source,
        }
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let base = list.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim().trim_start_matches('\u{feff}');
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((image, rest)) = line.split_once(',') else {
            return Err(ImageListError::Line {
                file,
                line: n + 1,
                message: format!("`{line}` is not `image,x,y,theta_deg`"),
            });
        };
        let numbers = crate::frames::csv::parse_numbers(rest, 3, "x,y,theta_deg");
        let v = match numbers {
            Ok(v) => v,
            // A first line of column names is a header.
            Err(_) if out.is_empty() && crate::frames::csv::is_header(line, 4) => continue,
            Err(message) => {
                return Err(ImageListError::Line {
                    file,
                    line: n + 1,
                    message,
                });
            }
        };
        let pose = match frame {
            PoseFrame::Robot => FramedPose::robot(v[0], v[1], v[2]),
            PoseFrame::Vision => FramedPose::vision(v[0], v[1], v[2]),
        };
        out.push(ListedImage {
            image: base.join(image.trim()),
            pose,
        });
    }
    if out.is_empty() {
        return Err(ImageListError::Empty { file });
    }
    Ok(out)
}

/// The observations of listed images, in list order (the index is the
/// line's place among the images); an image that does not load is skipped
/// with its reason.
pub fn collect_images<T: Send>(
    images: &[ListedImage],
    scene: &LoadedScene,
    jobs: Option<usize>,
    per_frame: &(dyn Fn(&Setup<'_>, Observation) -> Option<T> + Sync),
) -> Result<Collected<T>, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| RunError::Settings(format!("cannot start worker threads: {e}")))?;
    let built = scene.scene();
    let s = setup(scene, &built);
    let size = (scene.camera.width, scene.camera.height);
    let results: Vec<Result<Option<T>, SkippedFrame>> = pool.install(|| {
        images
            .par_iter()
            .enumerate()
            .map(|(k, li)| {
                let name = li.image.display().to_string();
                let frame =
                    crate::vision::load_rgb(&li.image, Some(size)).map_err(|e| SkippedFrame {
                        index: k as u64,
                        name: name.clone(),
                        code: "image".into(),
                        reason: e.to_string(),
                    })?;
                Ok(per_frame(
                    &s,
                    observe(&s, &frame, li.pose, k as u64, name, 0),
                ))
            })
            .collect()
    });
    let mut frames = Vec::new();
    let mut skipped = Vec::new();
    for r in results {
        match r {
            Ok(Some(t)) => frames.push(t),
            Ok(None) => {}
            Err(s) => skipped.push(s),
        }
    }
    Ok(Collected {
        frames,
        skipped,
        problems: Vec::new(),
        complete: true,
    })
}
