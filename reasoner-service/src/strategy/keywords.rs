//! A deterministic characterisation from the words of a description, for when no LLM answers.
//!
//! Each field starts at its middle value and is moved by cue words (lower-cased substrings):
//! "narrow", "aisle", "maze", "dense", "forest", "tree", "uneven", "open", "corridor",
//! "rooms", … The table is small on purpose: it should get the paper's three benchmark
//! descriptions (office, forest, warehouse) right and otherwise stay moderate.

use super::types::*;

/// Whether any cue appears in `text` (already lower-cased).
fn any(text: &str, cues: &[&str]) -> bool {
    cues.iter().any(|c| text.contains(c))
}

/// Characterises `description` by keywords; never fails (an empty text gives all middle
/// values).
pub fn characterise(description: &str) -> Characterisation {
    let t = description.to_lowercase();
    let narrow = any(&t, &["narrow", "aisle", "tight", "cramped", "tunnel"]);
    let corridors = any(&t, &["corridor", "hallway", "aisle", "passage"]);
    let open = any(&t, &["open", "outdoor", "field", "hall", "plaza", "wide"]);
    let dense = any(&t, &["dense", "densely", "cluttered", "packed", "crowded", "stacks"]);
    let sparse = any(&t, &["sparse", "few obstacles", "empty"]);
    let natural = any(&t, &["forest", "tree", "natural", "vegetation", "rock", "cave"]);
    let regular = any(&t, &["grid", "rows", "regular", "arranged", "shelves", "cubicle"]);
    let uneven = any(&t, &["uneven", "terrain", "slope", "hill", "rubble", "stairs"]);
    let maze = any(&t, &["maze", "labyrinth", "dead end", "dead-end", "cave", "tunnel"]);
    let rooms = any(&t, &["room", "office", "building", "cubicle"]);

    let openness = match (open && !narrow, narrow || (corridors && !open) || maze) {
        (true, _) => Openness::Open,
        (false, true) => Openness::Confined,
        _ => Openness::SemiOpen,
    };
    let complexity = if maze || (rooms && corridors) || (natural && dense) {
        Complexity::Complex
    } else if sparse || (open && !rooms && !natural) {
        Complexity::Simple
    } else {
        Complexity::Moderate
    };
    // Rooms off corridors and tunnels give few ways between areas; open ground and forests
    // many.
    let connectivity = if maze || (rooms && corridors) {
        Level3::Low
    } else if open || natural {
        Level3::High
    } else {
        Level3::Moderate
    };
    let corridor_width = if narrow {
        CorridorWidth::Narrow
    } else if open && !corridors {
        CorridorWidth::Wide
    } else {
        CorridorWidth::Moderate
    };
    let density = if dense {
        Density::Dense
    } else if sparse || (open && !natural) {
        Density::Sparse
    } else {
        Density::Moderate
    };
    let predictability = if natural || maze {
        Predictability::Irregular
    } else if regular || corridors {
        Predictability::Regular
    } else {
        Predictability::Mixed
    };
    let height_variation = if uneven {
        HeightVariation::Varied
    } else if natural || dense {
        HeightVariation::Moderate
    } else {
        HeightVariation::Flat
    };
    let hard = [narrow, dense, maze, uneven, natural].iter().filter(|&&b| b).count();
    let navigation_difficulty = match hard {
        0 => Level3::Low,
        1 => Level3::Moderate,
        _ => Level3::High,
    };
    let dead_end_probability = if maze || (rooms && corridors) || (narrow && dense) {
        Level3::High
    } else if open && !natural {
        Level3::Low
    } else {
        Level3::Moderate
    };
    let backtracking_necessity = match (connectivity, dead_end_probability) {
        (Level3::Low, _) | (_, Level3::High) => Level3::High,
        (Level3::High, Level3::Low) => Level3::Low,
        _ => Level3::Moderate,
    };
    Characterisation {
        spatial: Spatial { openness, complexity, connectivity, corridor_width },
        obstacles: Obstacles { density, predictability, height_variation },
        challenges: Challenges {
            navigation_difficulty,
            dead_end_probability,
            backtracking_necessity,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's benchmark descriptions.
    const INDOOR: &str =
        "modern indoor office building with long corridors, meeting rooms, and cubicle areas";
    const FOREST: &str =
        "outdoor forest environment with natural obstacles, trees, and uneven terrain";
    const WAREHOUSE: &str =
        "indoor warehouse composed of densely arranged box stacks forming narrow aisles";

    #[test]
    fn the_papers_three_descriptions_get_distinct_characters() {
        let (i, f, w) = (characterise(INDOOR), characterise(FOREST), characterise(WAREHOUSE));
        assert_eq!(i.spatial.connectivity, Level3::Low);
        assert_eq!(i.challenges.dead_end_probability, Level3::High);
        assert_eq!(f.obstacles.predictability, Predictability::Irregular);
        assert_eq!(f.obstacles.height_variation, HeightVariation::Varied);
        assert_eq!(f.spatial.openness, Openness::Open);
        assert_eq!(w.spatial.corridor_width, CorridorWidth::Narrow);
        assert_eq!(w.obstacles.density, Density::Dense);
        assert_eq!(w.spatial.openness, Openness::Confined);
        assert_ne!(i, f);
        assert_ne!(f, w);
    }

    #[test]
    fn an_empty_description_is_moderate() {
        let c = characterise("");
        assert_eq!(c.spatial.openness, Openness::SemiOpen);
        assert_eq!(c.challenges.navigation_difficulty, Level3::Low);
        assert_eq!(c.obstacles.density, Density::Moderate);
    }
}
