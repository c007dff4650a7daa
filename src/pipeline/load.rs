//! Loading everything one run needs from its files: world, camera,
//! thresholds, and for rendering a palette and box obstacles. Every command
//! of the CLI loads through here, so they agree on defaults and on what
//! becomes of warnings: they are returned, located in their files, for the
//! caller to show (nothing is printed here).

use std::path::Path;

use crate::camera::Camera;
use crate::config::{Diagnostic, Document, LoadError};
use crate::thresholds::Thresholds;
use crate::view::render::{ObstaclesFile, Palette};
use crate::view::scene::Scene;
use crate::world::World;

use super::Setup;
use crate::detect::IsolationMethod;

/// The Spanagel palette shipped with modelsight: the default for rendering.
const SHIPPED_PALETTE: &str = include_str!("../../worlds/spanagel-palette.ron");

/// The Spanagel palette modelsight ships (`worlds/spanagel-palette.ron`),
/// the palette of every render that names none.
pub fn shipped_palette() -> Result<Palette, LoadError> {
    Palette::from_document(&Document::from_text(
        "<built-in spanagel palette>",
        SHIPPED_PALETTE,
    ))
}

/// The files of one scene. Optional files fall back to what modelsight
/// ships: the Yamabico thresholds profile and the Spanagel palette; without
/// an obstacles file there are no boxes.
#[derive(Debug, Clone, Copy)]
pub struct SceneFiles<'a> {
    /// The world file (`worlds/*.ron`).
    pub world: &'a Path,
    /// The camera file (`cameras/*.ron`).
    pub camera: &'a Path,
    /// The thresholds file; `None`: the shipped Yamabico profile.
    pub thresholds: Option<&'a Path>,
    /// The palette (materials for `render`); `None`: the shipped Spanagel palette.
    pub palette: Option<&'a Path>,
    /// The box obstacles file (`render --obstacles`); `None`: no boxes.
    pub obstacles: Option<&'a Path>,
}

/// A scene's files, loaded and checked.
#[derive(Debug, Clone)]
pub struct LoadedScene {
    /// The world, checked, in metres.
    pub world: World,
    /// The camera, checked, in SI units.
    pub camera: Camera,
    /// The thresholds.
    pub thresholds: Thresholds,
    /// The palette.
    pub palette: Palette,
    /// The box obstacles, when a file was given.
    pub obstacles: Option<ObstaclesFile>,
    /// Every warning of every file, in the order the files are listed in
    /// [`SceneFiles`] (errors make [`SceneFiles::load`] fail instead).
    pub warnings: Vec<Diagnostic>,
}

impl<'a> SceneFiles<'a> {
    /// A world and a camera, everything else shipped.
    pub fn new(world: &'a Path, camera: &'a Path) -> SceneFiles<'a> {
        SceneFiles {
            world,
            camera,
            thresholds: None,
            palette: None,
            obstacles: None,
        }
    }

    /// The files given, in the order of the fields (paths aside, none of
    /// the defaults is read from disk).
    pub fn paths(&self) -> Vec<&'a Path> {
        let mut v = vec![self.world, self.camera];
        v.extend(self.thresholds);
        v.extend(self.palette);
        v.extend(self.obstacles);
        v
    }

    /// Read, parse and check every file; the first file with an error
    /// ends the load with its located diagnostics.
    pub fn load(&self) -> Result<LoadedScene, LoadError> {
        let mut warnings = Vec::new();
        let (world, w) = World::load(self.world)?;
        warnings.extend(w);
        let (camera, w) = Camera::load(self.camera)?;
        warnings.extend(w);
        // Angles of view in this camera's pixels (`Thresholds::for_camera`),
        // with a warning where the camera's geometry leaves the trusted
        // range outside what they serve.
        let (file, doc) = match self.thresholds {
            Some(p) => {
                let (t, w) = Thresholds::load(p)?;
                warnings.extend(w);
                (t, Document::read(p).ok())
            }
            None => (Thresholds::shipped_file(), None),
        };
        let fit = file.camera_fit(&camera);
        match doc {
            Some(doc) => warnings.extend(doc.locate(fit.issues)),
            None => warnings.extend(
                Document::from_text(
                    "(the shipped thresholds)",
                    include_str!("../../cameras/yamabico-thresholds.ron"),
                )
                .locate(fit.issues),
            ),
        }
        let thresholds = file.for_camera(&camera);
        let palette = match self.palette {
            Some(p) => Palette::load(p)?,
            None => shipped_palette()?,
        };
        let obstacles = self.obstacles.map(ObstaclesFile::load).transpose()?;
        Ok(LoadedScene {
            world,
            camera,
            thresholds,
            palette,
            obstacles,
            warnings,
        })
    }
}

impl LoadedScene {
    /// The world's surfaces for hidden-line removal (build once per run).
    pub fn scene(&self) -> Scene {
        Scene::build(&self.world)
    }

    /// What [`super::run_frame`] needs, over a scene built by [`LoadedScene::scene`].
    pub fn setup<'s>(
        &'s self,
        scene: &'s Scene,
        method: IsolationMethod,
        refine: bool,
    ) -> Setup<'s> {
        Setup {
            world: &self.world,
            scene,
            camera: &self.camera,
            thresholds: &self.thresholds,
            method,
            refine,
            explain: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(p: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
    }

    #[test]
    fn the_shipped_scene_loads_without_warnings() {
        let (w, c) = (
            repo("worlds/spanagel-5th.ron"),
            repo("cameras/yamabico-jvc.ron"),
        );
        let l = SceneFiles::new(&w, &c).load().unwrap();
        assert_eq!(l.camera.width, 646);
        assert_eq!(l.thresholds, Thresholds::yamabico());
        assert!(l.obstacles.is_none());
        // The Spanagel world's one warning, a reused instance name, is gone
        // (H23's instance is molding16b, issue 25).
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        // A world with one is loaded, its warning returned, located in it.
        let w = repo("tests/data/broken/warn-reused-name.ron");
        let l = SceneFiles::new(&w, &c).load().unwrap();
        let codes: Vec<&str> = l.warnings.iter().map(|d| d.code).collect();
        assert_eq!(codes, ["world::instance_name_reused"]);
        assert!(l.warnings[0].file.ends_with("warn-reused-name.ron"));
    }

    #[test]
    fn a_bad_file_fails_the_load_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let t = dir.path().join("t.ron");
        std::fs::write(&t, "Thresholds(name: \"x\")").unwrap();
        let (w, c) = (
            repo("worlds/spanagel-5th.ron"),
            repo("cameras/yamabico-jvc.ron"),
        );
        let files = SceneFiles {
            thresholds: Some(&t),
            ..SceneFiles::new(&w, &c)
        };
        let e = files.load().unwrap_err();
        assert!(format!("{e:?}").contains("t.ron"), "{e:?}");
        assert_eq!(files.paths(), [w.as_path(), c.as_path(), t.as_path()]);
    }
}
