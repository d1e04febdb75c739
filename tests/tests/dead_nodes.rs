//! Only the physics server removes dead iceoryx2 nodes (docs/model.md, "Faults"): iceoryx2's own
//! cleanup, when a node is created or destroyed and when a service is opened, is off in every
//! process of a run, so that a restarted module cannot remove a dead node before the server has
//! seen it dead.

use protocol::bus::{BellName, Bus, BusDomain, NodeLiveness, list_nodes, remove_dead_nodes};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

/// Set in the child process: the hexadecimal run id of the domain it joins and dies in.
const CHILD: &str = "YAMOR_TEST_DEAD_NODE_RUN";

/// What the child prints once it holds its ports.
const READY: &str = "the victim holds its ports";

const TEST: &str = "a_process_opening_the_bus_leaves_a_dead_node_for_the_physics_server";

/// Removes the domain's files, also when the test fails.
struct Cleanup(BusDomain);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = remove_dead_nodes(&self.0);
        let _ = self.0.remove_resources();
    }
}

/// The liveness of the node called `name` in `domain`, if it is listed.
fn liveness(domain: &BusDomain, name: &str) -> Option<NodeLiveness> {
    list_nodes(domain, false)
        .expect("lists the nodes")
        .into_iter()
        .find(|n| n.name.as_deref() == Some(name))
        .map(|n| n.liveness)
}

#[test]
fn a_process_opening_the_bus_leaves_a_dead_node_for_the_physics_server() {
    if let Ok(hex) = std::env::var(CHILD) {
        // The child: a participant of the run that is killed while it holds its ports.
        let run_id = u64::from_str_radix(&hex, 16).expect("a run id");
        let bus = Bus::open("victim", &BusDomain::for_run(run_id), 3).expect("opens the bus");
        let _ports = bus.participant_ports(BellName::Tick).expect("ports");
        println!("{READY}");
        loop {
            std::thread::sleep(Duration::from_secs(1));
        }
    }
    let run_id = launch::run::new_run_id();
    let domain = BusDomain::for_run(run_id);
    let _cleanup = Cleanup(domain.clone());
    let mut child = Command::new(std::env::current_exe().expect("the test binary"))
        .args(["--exact", TEST, "--nocapture", "--test-threads=1"])
        .env(CHILD, format!("{run_id:x}"))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts the child");
    // Killed only once its ports exist: a process killed while it creates a service leaves the
    // service half made, which is another story.
    let stdout = child.stdout.take().expect("the child's stdout");
    let (said, heard) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if line.contains(READY) {
                let _ = said.send(());
            }
        }
    });
    if heard.recv_timeout(Duration::from_secs(60)).is_err() {
        let _ = child.kill();
        panic!("the child never joined the bus");
    }
    assert_eq!(liveness(&domain, "victim"), Some(NodeLiveness::Alive));
    child.kill().expect("SIGKILL");
    child.wait().expect("reaped");
    assert_eq!(liveness(&domain, "victim"), Some(NodeLiveness::Dead));

    // Another process of the run joins, opens the services the dead node held ports on, and
    // leaves, as a restarted module does: the dead node is still there for the server to see.
    {
        let bus = Bus::open("newcomer", &domain, 3).expect("opens the bus");
        let _ports = bus.participant_ports(BellName::Tick).expect("ports");
    }
    assert_eq!(
        liveness(&domain, "victim"),
        Some(NodeLiveness::Dead),
        "another process removed the dead node"
    );
    // The server's removal does remove it.
    assert_eq!(remove_dead_nodes(&domain).expect("removes"), ["victim"]);
    assert_eq!(liveness(&domain, "victim"), None);
}
