//! How several rackets share the work (thesis §5.1, "the coordination and cooperation of the
//! rackets"), measured from the frames of played episodes: who hits each ball, whether the
//! racket that was nearer its landing point took it, how often the rackets come within a frame
//! of colliding or collide, and how far apart they keep.

use super::{play_episode_observed, EpisodeResult};
use crate::policy::Agent;
use pong_env::{Game, State, MAX_BALLS, MAX_RACKETS};
use rayon::prelude::*;

/// Coordination counts of one or more episodes (sums; [`Coordination::merge`] adds them).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Coordination {
    /// Episodes.
    pub episodes: u64,
    /// Frames played.
    pub frames: u64,
    /// Hits made by each racket (its index in the state).
    pub hits_by_racket: [u64; MAX_RACKETS],
    /// Hits made by the racket that was nearest to where the ball then landed, measured when
    /// the ball last left the floor (or at the episode's start): the natural racket for it.
    pub nearer_took: u64,
    /// Episodes ended by a racket collision.
    pub collisions: u64,
    /// Frames after which two rackets were within one frame of colliding: their gap (edge to
    /// edge) below twice the racket speed, so that moving towards each other would collide.
    pub close_frames: u64,
    /// Sum over frames of the distance between neighbouring racket centres (px, averaged over
    /// the neighbouring pairs of a frame).
    pub distance_sum: f64,
}

impl Coordination {
    /// Hits counted (all rackets).
    pub fn hits(&self) -> u64 {
        self.hits_by_racket.iter().sum()
    }

    /// The share of hits made by racket `i` (NaN without hits).
    pub fn share_of(&self, i: usize) -> f64 {
        self.hits_by_racket[i] as f64 / self.hits() as f64
    }

    /// The share of hits made by the racket that was nearer the landing point (NaN without hits).
    pub fn nearer_share(&self) -> f64 {
        self.nearer_took as f64 / self.hits() as f64
    }

    /// The share of episodes ended by a collision.
    pub fn collision_rate(&self) -> f64 {
        self.collisions as f64 / self.episodes.max(1) as f64
    }

    /// The share of frames that left two rackets within a frame of colliding.
    pub fn close_share(&self) -> f64 {
        self.close_frames as f64 / self.frames.max(1) as f64
    }

    /// Mean distance between neighbouring racket centres, px.
    pub fn mean_distance(&self) -> f64 {
        self.distance_sum / self.frames.max(1) as f64
    }

    /// Adds `other`'s counts.
    pub fn merge(&mut self, other: &Coordination) {
        self.episodes += other.episodes;
        self.frames += other.frames;
        for (a, b) in self.hits_by_racket.iter_mut().zip(&other.hits_by_racket) {
            *a += b;
        }
        self.nearer_took += other.nearer_took;
        self.collisions += other.collisions;
        self.close_frames += other.close_frames;
        self.distance_sum += other.distance_sum;
    }
}

/// Counts one episode's coordination frame by frame.
#[derive(Clone, Debug)]
pub struct Watcher<'g> {
    game: &'g Game,
    /// Where the rackets were when each ball last left the floor.
    at_launch: [[f64; MAX_RACKETS]; MAX_BALLS],
    /// The counts so far.
    pub counts: Coordination,
}

impl<'g> Watcher<'g> {
    /// A watcher of an episode of `game` that starts from `start`.
    pub fn new(game: &'g Game, start: &State) -> Self {
        Watcher {
            game,
            at_launch: [start.rackets; MAX_BALLS],
            counts: Coordination {
                episodes: 1,
                ..Coordination::default()
            },
        }
    }

    /// The frame from `before` to `after`.
    pub fn frame(&mut self, before: &State, after: &State) {
        let (m, cfg) = (self.game.n_rackets(), self.game.config());
        let c = &mut self.counts;
        c.frames += 1;
        // A hit turns a falling ball up at the floor: it is then within one frame's fall of
        // it (docs/game.md §1.4). Vertical wind may turn a slow ball up in the air too (§1.8),
        // which neither adds a hit nor happens that low.
        let hit = after.hits > before.hits;
        let low = cfg.height - cfg.ball_radius - cfg.max_abs_vy();
        for b in 0..self.game.n_balls() {
            let (was, is) = (&before.balls[b], &after.balls[b]);
            if !(hit && was.vy > 0.0 && is.vy < 0.0 && is.y >= low) {
                continue;
            }
            let hitter = nearest(&after.rackets[..m], is.x);
            c.hits_by_racket[hitter] += 1;
            c.nearer_took += u64::from(nearest(&self.at_launch[b][..m], is.x) == hitter);
            self.at_launch[b] = after.rackets;
        }
        if m < 2 {
            return;
        }
        if self.game.rackets_collide(after) {
            c.collisions += 1;
        }
        let mut centres = after.rackets;
        centres[..m].sort_by(f64::total_cmp);
        let gaps = centres[..m].windows(2).map(|p| p[1] - p[0]);
        let (mut sum, mut close) = (0.0, false);
        for d in gaps {
            sum += d;
            close |= d - cfg.racket_width < 2.0 * cfg.racket_speed;
        }
        c.distance_sum += sum / (m - 1) as f64;
        c.close_frames += u64::from(close);
    }
}

/// The racket whose centre is nearest `x` (the lowest index among equals, as the game's
/// hit rule).
fn nearest(rackets: &[f64], x: f64) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, &c) in rackets.iter().enumerate() {
        let d = (x - c).abs();
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// Plays episodes `seed, seed + 1, …` in parallel as [`super::evaluate`] does and returns
/// every episode's result with the coordination counts of them all.
pub fn evaluate_coordination<F>(
    game: &Game,
    make_agent: F,
    episodes: u64,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> (Vec<EpisodeResult>, Coordination)
where
    F: Fn() -> Box<dyn Agent> + Sync,
{
    let played: Vec<(EpisodeResult, Coordination)> = (0..episodes)
        .into_par_iter()
        .map_init(&make_agent, |agent, i| {
            let mut watcher = Watcher::new(game, &game.reset(seed + i));
            let r = play_episode_observed(game, agent.as_mut(), seed + i, &mut |b, a| {
                watcher.frame(b, a)
            });
            progress();
            (r, watcher.counts)
        })
        .collect();
    let mut total = Coordination::default();
    let mut results = Vec::with_capacity(played.len());
    for (r, c) in played {
        total.merge(&c);
        results.push(r);
    }
    (results, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{OracleAgent, RandomAgent};
    use pong_env::EnvConfig;

    /// A hand-made frame: a ball bouncing off the right racket, which was also the nearer one
    /// at launch; rackets 100 px apart with width 50 and speed 10: a gap of 50 ≥ 20, not close.
    #[test]
    fn one_hit_by_hand() {
        let game = Game::new(EnvConfig::double()).unwrap();
        let mut before = game.reset(0);
        before.rackets[0] = 150.0;
        before.rackets[1] = 250.0;
        before.balls[0].x = 240.0;
        before.balls[0].y = 172.0;
        before.balls[0].vy = 3.0;
        let mut w = Watcher::new(&game, &before);
        let mut after = before;
        after.balls[0].vy = -3.0;
        // Turned up in the air (vertical wind), no hit: not counted.
        w.frame(&before, &after);
        assert_eq!(w.counts.hits(), 0);
        w.counts = Coordination {
            episodes: 1,
            ..Coordination::default()
        };
        after.hits = 1;
        after.balls[0].y = 173.0;
        w.frame(&before, &after);
        assert_eq!(w.counts.hits_by_racket[..2], [0, 1]);
        assert_eq!(w.counts.nearer_took, 1);
        assert_eq!(w.counts.distance_sum, 100.0);
        assert_eq!((w.counts.close_frames, w.counts.collisions), (0, 0));
        // Within a frame of colliding: 65 px apart, a gap of 15 < 2·speed.
        let cfg = game.config();
        assert!(65.0 - cfg.racket_width < 2.0 * cfg.racket_speed, "{cfg:?}");
        after.rackets[1] = 215.0;
        w.frame(&after, &after);
        assert_eq!(w.counts.close_frames, 1);
    }

    /// Every hit of a played episode is counted once and attributed to some racket, the
    /// episode's count agrees with the state's, and the counts do not depend on the threads.
    #[test]
    fn counts_agree_with_the_episodes() {
        let game = Game::new(EnvConfig::double()).unwrap();
        let oracle = || Box::new(OracleAgent::default()) as Box<dyn Agent>;
        let (results, c) = evaluate_coordination(&game, oracle, 6, 77, &|| {});
        let hits: u64 = results.iter().map(|r| r.hits).sum();
        assert_eq!(c.hits(), hits);
        assert_eq!(c.episodes, 6);
        assert_eq!(c.frames, results.iter().map(|r| r.steps).sum::<u64>());
        assert_eq!(c.collisions, 0, "the oracle never collides");
        let random = || Box::new(RandomAgent::default()) as Box<dyn Agent>;
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let one = pool(1).install(|| evaluate_coordination(&game, random, 40, 5, &|| {}).1);
        let two = pool(2).install(|| evaluate_coordination(&game, random, 40, 5, &|| {}).1);
        assert_eq!(one, two);
        assert!(one.collisions > 0, "random rackets collide sometimes");
        assert!(one.hits() > 0);
    }
}
