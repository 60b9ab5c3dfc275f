//! `swarm-world`: the world process on its own (the `swarm` executable also takes this
//! role as `swarm world ...`). Usage: `swarm-world --run-dir DIR --run-id ID`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match swarm_ipc::WorldArgs::parse(&args) {
        Ok(a) => std::process::exit(swarm_world::process::main(a)),
        Err(e) => {
            swarm_ipc::eline!("swarm-world: {}", swarm_ipc::chain(&e));
            std::process::exit(2);
        }
    }
}
