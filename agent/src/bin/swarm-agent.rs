//! `swarm-agent`: one agent process on its own (the `swarm` executable also takes this
//! role as `swarm agent ...`).
//! Usage: `swarm-agent --run-dir DIR --run-id ID --id N --world-pid PID [--hostile]`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match swarm_ipc::AgentArgs::parse(&args) {
        Ok(a) => std::process::exit(swarm_agent::process::main(a)),
        Err(e) => {
            swarm_ipc::eline!("swarm-agent: {}", swarm_ipc::chain(&e));
            std::process::exit(2);
        }
    }
}
