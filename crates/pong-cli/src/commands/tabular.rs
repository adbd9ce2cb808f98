//! `pongsearch tabular`: the thesis's 9-state node problem by Q- and V-learning (its tables 2.3
//! and 2.5).

use crate::args::JsonArg;
use pong_agents::learn::tabular as tab;
use serde::Serialize;

#[derive(Serialize)]
struct TabularJson {
    q: Vec<[f64; 2]>,
    v: Vec<f64>,
}

pub fn run(args: JsonArg) -> anyhow::Result<()> {
    let q = tab::q_learning();
    let v = tab::v_learning();
    println!("the thesis's node problem (γ = α = 1), converged");
    print!("{:<8}", "s");
    (1..=9).for_each(|s| print!("{s:>6}"));
    println!();
    for (name, row) in [
        ("Q(s,0)", q.iter().map(|r| r[0]).collect::<Vec<_>>()),
        ("Q(s,1)", q.iter().map(|r| r[1]).collect()),
        ("V(s)", v.to_vec()),
    ] {
        print!("{name:<8}");
        row.iter().for_each(|x| print!("{x:>6}"));
        println!();
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&TabularJson {
                q: q.to_vec(),
                v: v.to_vec()
            })?
        );
    }
    Ok(())
}
