//! Unit tests of the trainer: parameters, the update rule, seeds, loop
//! erasure, the action choice, truncation.

use crate::learn::*;
use crate::rewards::ReferenceRewards;

#[test]
fn out_of_range_parameters_are_typed_errors() {
    let maze = Maze::paper();
    let r = ReferenceRewards::default();
    let with = |f: fn(&mut Config)| {
        let mut c = Config::default();
        f(&mut c);
        train(&maze, &c, &r).err()
    };
    assert!(matches!(with(|c| c.alpha = 0.0), Some(Error::AlphaOutOfRange(v)) if v == 0.0));
    assert!(matches!(with(|c| c.alpha = 1.5), Some(Error::AlphaOutOfRange(v)) if v == 1.5));
    assert!(matches!(
        with(|c| c.alpha = f64::NAN),
        Some(Error::AlphaOutOfRange(_))
    ));
    assert!(matches!(with(|c| c.gamma = -0.1), Some(Error::GammaOutOfRange(v)) if v == -0.1));
    assert!(matches!(with(|c| c.gamma = 1.1), Some(Error::GammaOutOfRange(v)) if v == 1.1));
    assert!(matches!(with(|c| c.greedy = 2.0), Some(Error::GreedyOutOfRange(v)) if v == 2.0));
    assert!(matches!(
        with(|c| c.episodes = 0),
        Some(Error::ZeroEpisodes)
    ));
    assert!(matches!(
        with(|c| c.max_steps_per_episode = 0),
        Some(Error::ZeroMaxSteps)
    ));
    // The edges of the ranges are allowed.
    assert!(with(|c| c.alpha = 1.0).is_none());
    assert!(
        with(|c| {
            c.gamma = 0.0;
            c.greedy = 0.0;
            c.episodes = 1;
        })
        .is_none()
    );
}

#[test]
fn non_finite_rewards_are_rejected() {
    let maze = Maze::paper();
    let nan = |_: &Maze, _: &crate::Transition| crate::Feedback {
        reward: f64::NAN,
        ends: false,
    };
    assert!(matches!(
        train(&maze, &Config::default(), &nan),
        Err(Error::NonFiniteReward { .. })
    ));
}

#[test]
fn one_step_update_matches_the_formula() {
    // S next to G: the only rewarding move gives Q = alpha * 1 at once.
    let maze = Maze::parse("SG\n").unwrap();
    let cfg = Config {
        episodes: 1,
        greedy: 1.0,
        alpha: 0.5,
        ..Config::default()
    };
    let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
    let ep = t.episodes[0];
    assert_eq!(ep.end, EpisodeEnd::Goal);
    // Every update before the goal adds 0 (all values 0, rewards 0).
    assert_eq!(t.q.get(maze.start(), Action::Right), 0.5);
    assert_eq!(ep.cost, 0.5);
    assert_eq!(ep.reward, 1.0);
}

#[test]
fn same_seed_same_run_different_seed_different_run() {
    let maze = Maze::paper();
    let r = ReferenceRewards::default();
    let cfg = Config {
        episodes: 50,
        ..Config::default()
    };
    let a = train(&maze, &cfg, &r).unwrap();
    let b = train(&maze, &cfg, &r).unwrap();
    assert_eq!(a, b);
    let c = train(&maze, &Config { seed: 1, ..cfg }, &r).unwrap();
    assert_ne!(a.episodes, c.episodes);
}

#[test]
fn loop_erasure_cuts_every_return_and_restores_its_scratch() {
    let mut erased = Vec::new();
    let mut position = vec![OFF_PATH; 10];
    // 0 1 2 1 3 4 3 5: the loops 1-2-1 and 3-4-3 go.
    erase_loops(&[0, 1, 2, 1, 3, 4, 3, 5], &mut erased, &mut position);
    assert_eq!(erased, [0, 1, 3, 5]);
    assert!(position.iter().all(|&p| p == OFF_PATH));
    // A loop back to the start, and nested loops.
    erase_loops(&[0, 1, 0, 2, 3, 4, 3, 2, 6], &mut erased, &mut position);
    assert_eq!(erased, [0, 2, 6]);
    erase_loops(&[7], &mut erased, &mut position);
    assert_eq!(erased, [7]);
}

#[test]
fn choice_frequencies_follow_greedy_and_break_ties_uniformly() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 200_000;
    // Two tied best actions (right, left), greedy 0.9: each gets
    // 0.45 + 0.025, the others 0.025.
    let row = [0.0, -1.0, 0.5, 0.5];
    let g = GreedyThreshold::new(0.9);
    let mut counts = [0usize; 4];
    for _ in 0..n {
        counts[choose(&row, g, &mut rng)] += 1;
    }
    let expect = [0.025, 0.025, 0.475, 0.475];
    for (c, e) in counts.iter().zip(expect) {
        let f = *c as f64 / n as f64;
        // Five standard deviations of a binomial share.
        let sd = (e * (1.0 - e) / n as f64).sqrt();
        assert!((f - e).abs() < 5.0 * sd, "{counts:?}");
    }
    // Greedy 1 never explores; greedy 0 ignores the values.
    let one = GreedyThreshold::new(1.0);
    assert!((0..10_000).all(|_| choose(&[0.0, 0.0, 1.0, 0.0], one, &mut rng) == 2));
    let zero = GreedyThreshold::new(0.0);
    let mut seen = [false; 4];
    for _ in 0..1000 {
        seen[choose(&[0.0, 0.0, 1.0, 0.0], zero, &mut rng)] = true;
    }
    assert_eq!(seen, [true; 4]);
}

#[test]
fn truncation_cuts_long_episodes() {
    // Greedy 1 with all-zero values and no walls: a random walk that
    // cannot end within 3 moves on a 5-cell corridor from the far end.
    let maze = Maze::parse("S...G\n").unwrap();
    let cfg = Config {
        episodes: 1,
        max_steps_per_episode: 3,
        ..Config::default()
    };
    let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
    assert_eq!(t.episodes[0].end, EpisodeEnd::Truncated);
    assert_eq!(t.episodes[0].steps, 3);
    assert!(t.best_route.is_none());
}

/// The maximum of four values wherever it stands, and with ties.
#[test]
fn max4_finds_the_largest_in_any_position() {
    for row in [
        [4.0, 1.0, 2.0, 3.0],
        [1.0, 4.0, 3.0, 2.0],
        [2.0, 1.0, 4.0, 3.0],
        [3.0, 2.0, 1.0, 4.0],
        [-1.0, -2.0, -3.0, -4.0],
        [0.5, 0.5, 0.5, 0.5],
    ] {
        let want = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max4(&row), want, "{row:?}");
    }
}

/// On a two-cell corridor between walls every successful walk is start,
/// goal (a border bump stays put and is not a move; a wall ends the
/// episode): all routes and walks are equal, so the best ones are those of
/// the first successful episode. Over ten seeds, some of which fail first.
#[test]
fn the_best_route_and_walk_are_the_first_of_equals() {
    let maze = Maze::parse("##\nSG\n##\n").unwrap();
    let two = [maze.start(), maze.goal()];
    let mut late_first = 0;
    for seed in 0..10 {
        let cfg = Config {
            episodes: 40,
            greedy: 0.5,
            seed,
            ..Config::default()
        };
        let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
        let goals: Vec<usize> = (0..cfg.episodes)
            .filter(|&e| t.episodes[e].end == EpisodeEnd::Goal)
            .collect();
        assert!(goals.len() > 10, "seed {seed}: {goals:?}");
        let first = goals[0];
        late_first += usize::from(first > 0);
        assert_eq!(t.best_episode, Some(first), "seed {seed}");
        let (walk_episode, walk) = t.best_walk.as_ref().unwrap();
        assert_eq!(*walk_episode, first, "seed {seed}");
        assert_eq!(walk.cells(), two);
        assert_eq!(t.best_route.as_ref().unwrap().cells(), two);
    }
    assert!(
        late_first >= 2,
        "only {late_first} seeds fail their first episode"
    );
}

/// On an open maze: the best walk is a walk from start to goal of one of
/// the successful episodes, no longer in moves than any successful
/// episode's steps (bumps count as steps, not as moves), and the best
/// route, its loops cut, is no longer than the best walk and has no cell
/// twice.
#[test]
fn the_best_walk_is_no_longer_than_any_success_and_the_route_is_loop_free() {
    let maze = Maze::parse("S....\n.#.#.\n.....\n.#.#.\n....G\n").unwrap();
    let cfg = Config {
        episodes: 300,
        ..Config::default()
    };
    let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
    let (e, walk) = t.best_walk.as_ref().unwrap();
    assert_eq!(t.episodes[*e].end, EpisodeEnd::Goal);
    let cells = walk.cells();
    assert_eq!(
        (cells[0], *cells.last().unwrap()),
        (maze.start(), maze.goal())
    );
    for w in cells.windows(2) {
        let d =
            (w[0].row as i64 - w[1].row as i64).abs() + (w[0].col as i64 - w[1].col as i64).abs();
        assert_eq!(d, 1, "not a move: {:?}", w);
    }
    for (i, s) in t.episodes.iter().enumerate() {
        if s.end == EpisodeEnd::Goal {
            assert!(
                cells.len() - 1 <= s.steps,
                "episode {i}: {} steps, best walk {} moves",
                s.steps,
                cells.len() - 1
            );
        }
    }
    assert!(cells.len() - 1 <= t.episodes[*e].steps);
    let route = t.best_route.as_ref().unwrap().cells();
    assert!(route.len() <= cells.len());
    let mut seen = std::collections::HashSet::new();
    assert!(
        route.iter().all(|c| seen.insert(*c)),
        "a cell twice: {route:?}"
    );
    // The BFS shortest route here has 8 moves; 300 episodes find it.
    assert_eq!(route.len() - 1, 8);
}

/// In a corridor walled all round no move is a border bump (every wall
/// ends the episode), so a successful episode's steps are its walk's
/// moves: the best walk is the first success with the fewest steps. Over
/// ten seeds, in some of which a shorter walk comes after a longer one.
#[test]
fn without_bumps_the_best_walk_is_the_first_fewest_steps() {
    let maze = Maze::parse("######\n#S..G#\n######\n").unwrap();
    let mut improved = 0;
    for seed in 0..10 {
        let cfg = Config {
            episodes: 60,
            greedy: 0.5,
            seed,
            ..Config::default()
        };
        let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
        let goals: Vec<(usize, usize)> = (0..cfg.episodes)
            .filter(|&e| t.episodes[e].end == EpisodeEnd::Goal)
            .map(|e| (t.episodes[e].steps, e))
            .collect();
        let &(fewest, first) = goals.iter().min().expect("some episode succeeds");
        improved += usize::from(goals[0].0 > fewest);
        let (e, walk) = t.best_walk.as_ref().unwrap();
        assert_eq!((walk.cells().len() - 1, *e), (fewest, first), "seed {seed}");
    }
    assert!(
        improved >= 3,
        "only {improved} seeds improve on their first success"
    );
}

/// A walk that comes back to the same cell twice: each return cuts the loop
/// since the last visit, so the cell is on the route once.
#[test]
fn loop_erasure_cuts_a_second_return_to_the_same_cell() {
    let mut erased = Vec::new();
    let mut position = vec![OFF_PATH; 10];
    erase_loops(&[0, 1, 2, 1, 2, 1, 3], &mut erased, &mut position);
    assert_eq!(erased, [0, 1, 3]);
    erase_loops(&[4, 5, 4, 6, 4, 7, 8, 7, 9], &mut erased, &mut position);
    assert_eq!(erased, [4, 7, 9]);
    assert!(position.iter().all(|&p| p == OFF_PATH));
}

/// The biased low halves of Lemire's multiply-shift for 2, 3 and 4 choices,
/// by hand: 2^32 = 4,294,967,296 = 2 x 2,147,483,648 = 3 x 1,431,655,765 + 1
/// = 4 x 1,073,741,824.
#[test]
fn lemire_rejection_thresholds_are_two_to_the_32_mod_n() {
    assert_eq!(LEMIRE_REJECT[2..], [0, 1, 0]);
}

/// One 64-bit draw per choice, tied or not (the documented contract that
/// makes a run's random stream, and so its seed, mean the same thing):
/// ChaCha8's word position advances by two 32-bit words per call. A
/// fallback draw (probability under 4 in 2^32) would add more.
#[test]
fn each_choice_takes_one_64_bit_draw() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let g = GreedyThreshold::new(0.5);
    let rows = [
        [0.0, 1.0, 1.0, 1.0],
        [0.0, 0.0, 1.0, 2.0],
        [3.0, 3.0, 0.0, 0.0],
        [0.0; 4],
    ];
    let n = 20_000u128;
    for k in 0..n {
        choose(&rows[k as usize % rows.len()], g, &mut rng);
    }
    assert_eq!(rng.get_word_pos(), 2 * n);
}

/// In an open 3 x 3 room a loop-erased walk from corner to corner takes 4,
/// 6 or 8 moves: over 200 episodes of a half-greedy agent the shortest
/// route kept is the BFS one, 4 moves, for every seed.
#[test]
fn the_best_route_is_the_shortest_loop_erased_walk() {
    let maze = Maze::parse("S..\n...\n..G\n").unwrap();
    for seed in 0..10 {
        let cfg = Config {
            episodes: 200,
            greedy: 0.5,
            seed,
            ..Config::default()
        };
        let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
        let route = t.best_route.as_ref().expect("some episode succeeds");
        assert_eq!(
            route.cells().len() - 1,
            4,
            "seed {seed}: {:?}",
            route.cells()
        );
    }
}
