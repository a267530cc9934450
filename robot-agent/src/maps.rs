//! Folders of map files, as `bench --maps` and `train --maps` read them.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Whether `p` names a map file by its extension.
fn is_map_file(p: &Path) -> bool {
    p.is_file()
        && p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| matches!(e, "png" | "yaml" | "yml"))
}

/// Map files in `dir`, sorted by path: every `.png`, `.yaml` and `.yml` file in it, and each
/// subfolder's `map.yaml` (the layout of `maps/real/`: one map per folder with its image and
/// README).
///
/// # Errors
/// [`Error::MapFolder`] when `dir` cannot be listed, [`Error::NoMaps`] when it holds none.
pub fn map_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| Error::MapFolder { path: dir.into(), source })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .map(|p| if p.is_dir() { p.join("map.yaml") } else { p })
        .filter(|p| is_map_file(p))
        .filter(|p| p.to_str().is_some())
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(Error::NoMaps { path: dir.into() });
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_agent::scenario::WorldSource;
    use fare_sim::generate::WorldSize;

    #[test]
    fn a_maps_folder_lists_its_map_files_and_each_subfolders_map_yaml() {
        let dir = tempfile::tempdir().unwrap();
        let world = WorldSource::parse("forest", WorldSize::Small, 3).unwrap().build().unwrap();
        let yaml = dir.path().join("forest.yaml");
        fare_sim::mapfile::ros::save(&world, &yaml).unwrap();
        std::fs::write(dir.path().join("notes.txt"), "not a map").unwrap();
        assert_eq!(map_files(dir.path()).unwrap(), vec![yaml.clone()]);
        // One map per subfolder, as maps/real/ holds them.
        let sub = dir.path().join("house");
        std::fs::create_dir(&sub).unwrap();
        fare_sim::mapfile::ros::save(&world, &sub.join("map.yaml")).unwrap();
        assert_eq!(map_files(dir.path()).unwrap(), vec![yaml, sub.join("map.yaml")]);
        assert!(matches!(map_files(&dir.path().join("none")), Err(Error::MapFolder { .. })));
        let empty = tempfile::tempdir().unwrap();
        assert!(matches!(map_files(empty.path()), Err(Error::NoMaps { .. })));
    }
}
