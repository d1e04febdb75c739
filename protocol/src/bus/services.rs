//! Opening the run's services, all with the same settings.

use super::BusDomain;
use super::bell::{Bell, BellError, BellName};
use super::payload::{Answer, Header, StateEnvelope, TickMessage, TopologyMessage};
use crate::message::MasterBroadcast;
use crate::names::ProcessName;
use iceoryx2::node::NodeView;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;

/// Publishes ticks (the physics server).
pub type TickPublisher = Publisher<ipc::Service, TickMessage, ()>;
/// Receives ticks (modules, master).
pub type TickSubscriber = Subscriber<ipc::Service, TickMessage, ()>;
/// Publishes answers (modules, master).
pub type AnswerPublisher = Publisher<ipc::Service, Answer, ()>;
/// Receives answers (the physics server).
pub type AnswerSubscriber = Subscriber<ipc::Service, Answer, ()>;
/// Wakes the physics server: the answer [`Bell`].
pub type AnswerNotifier = Bell;
/// Blocks until an answer arrives: the answer [`Bell`].
pub type AnswerListener = Bell;
/// Wakes the participants for a tick, and blocks until one arrives: the tick [`Bell`].
pub type TickBell = Bell;

/// The server's two tick bells: the modules sleep on one ([`BellName::Tick`]), the master on the
/// other ([`BellName::Pose`]), so that an early tick ([`super::TickFlag::Early`]) wakes only the
/// modules and the tick's state after it only the master.
#[derive(Debug)]
pub struct TickBells {
    /// Rung for every tick the modules act on, and at the stop.
    pub modules: Bell,
    /// Rung for every tick with its state, and at the stop.
    pub master: Bell,
}
/// Publishes one module's states.
pub type StatePublisher = Publisher<ipc::Service, StateEnvelope, ()>;
/// Receives a parent's states.
pub type StateSubscriber = Subscriber<ipc::Service, StateEnvelope, ()>;
/// Publishes the topology (the master).
pub type TopologyPublisher = Publisher<ipc::Service, TopologyMessage, ()>;
/// Receives the topology (modules).
pub type TopologySubscriber = Subscriber<ipc::Service, TopologyMessage, ()>;
/// Publishes parameter vectors (the master).
pub type ParameterPublisher = Publisher<ipc::Service, [u8], Header>;
/// Receives parameter vectors (modules).
pub type ParameterSubscriber = Subscriber<ipc::Service, [u8], Header>;

/// Opening or using the bus failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum BusError {
    #[error("bus domain: {what}: {source}")]
    Domain {
        what: String,
        #[source]
        source: Cause,
    },
    #[error("cannot create the iceoryx2 node '{node}': {source}")]
    Node {
        node: String,
        #[source]
        source: Cause,
    },
    #[error("cannot open service '{service}': {source}")]
    Open {
        service: String,
        #[source]
        source: Cause,
    },
    #[error("cannot create a port on '{service}': {source}")]
    Port {
        service: String,
        #[source]
        source: Cause,
    },
    #[error("cannot send on '{service}': {source}")]
    Send {
        service: String,
        #[source]
        source: Cause,
    },
    #[error(transparent)]
    Bell(#[from] BellError),
}

/// The error iceoryx2 (or the encoder) gave, kept whole as a [`BusError`]'s source (shared, so
/// that the error stays `Clone`).
pub type Cause = std::sync::Arc<dyn std::error::Error + Send + Sync + 'static>;

impl BusError {
    /// Sending on `service` failed: maps iceoryx2's error.
    pub fn send<E: std::error::Error + Send + Sync + 'static>(
        service: &str,
    ) -> impl Fn(E) -> BusError + '_ {
        move |e| BusError::Send {
            service: service.to_string(),
            source: std::sync::Arc::new(e),
        }
    }

    fn domain<E: std::error::Error + Send + Sync + 'static>(what: String, e: E) -> BusError {
        BusError::Domain {
            what,
            source: std::sync::Arc::new(e),
        }
    }
}

/// The iceoryx2 configuration of `domain`: its prefix and root, and none of iceoryx2's own
/// removal of dead nodes (by default a node's creation and destruction, and a service's opening,
/// remove every dead node they find): only the physics server removes them, explicitly
/// ([`remove_dead_nodes`]), once it has seen them dead (docs/model.md, "Faults").
fn domain_config(domain: &BusDomain) -> Result<Config, BusError> {
    let mut config = Config::default();
    config.global.node.cleanup_dead_nodes_on_creation = false;
    config.global.node.cleanup_dead_nodes_on_destruction = false;
    config.global.service.cleanup_dead_nodes_on_open = false;
    config.global.prefix = FileName::new(domain.prefix.as_bytes())
        .map_err(|e| BusError::domain(format!("prefix '{}'", domain.prefix), e))?;
    let root = domain.root.to_string_lossy();
    let root =
        Path::new(root.as_bytes()).map_err(|e| BusError::domain(format!("root '{root}'"), e))?;
    config.global.set_root_path(&root);
    Ok(config)
}

/// What iceoryx2's node listing says about one node of the domain.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NodeLiveness {
    /// Its process is alive.
    Alive,
    /// Its process died without cleaning up.
    Dead,
    /// It cannot be told (no permission, or a node half created or half removed).
    Unknown,
}

/// One node of a listing: its name (`None` when the listing could not read it) and liveness.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ListedNode {
    pub name: Option<String>,
    pub liveness: NodeLiveness,
}

/// Removes the stale resources of every dead node in `domain` (a process killed without
/// cleaning up) and returns the names of those nodes.
pub fn remove_dead_nodes(domain: &BusDomain) -> Result<Vec<String>, BusError> {
    Ok(list_nodes(domain, true)?
        .into_iter()
        .filter(|n| n.liveness == NodeLiveness::Dead)
        .map(|n| n.name.unwrap_or_else(|| "unnamed".into()))
        .collect())
}

/// Every node of `domain` and its liveness; with `remove_dead`, removes the stale resources of
/// the dead ones. A dead node stays dead in the answer when its removal fails (for instance
/// because another process is removing it at the same moment: iceoryx2's
/// `AnotherInstanceIsCleaningUpTheNode`), so that what the caller learns does not depend on who
/// cleans up.
pub fn list_nodes(domain: &BusDomain, remove_dead: bool) -> Result<Vec<ListedNode>, BusError> {
    list_nodes_in(&domain_config(domain)?, remove_dead)
}

fn list_nodes_in(config: &Config, remove_dead: bool) -> Result<Vec<ListedNode>, BusError> {
    let mut nodes = Vec::new();
    Node::<ipc::Service>::list(config, |state| {
        let listed = match state {
            NodeState::Alive(view) => ListedNode {
                name: view.details().as_ref().map(|d| d.name().to_string()),
                liveness: NodeLiveness::Alive,
            },
            NodeState::Dead(view) => {
                let name = view.details().as_ref().map(|d| d.name().to_string());
                if remove_dead && let Err(e) = view.try_remove_stale_resources() {
                    tracing::warn!(node = ?name, "cannot remove a dead node's resources: {e:?}");
                }
                ListedNode {
                    name,
                    liveness: NodeLiveness::Dead,
                }
            }
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => ListedNode {
                name: None,
                liveness: NodeLiveness::Unknown,
            },
        };
        nodes.push(listed);
        CallbackProgression::Continue
    })
    .map_err(|e| BusError::domain("cannot list the nodes".into(), e))?;
    Ok(nodes)
}

/// Takes group and other access away from the domain's shared-memory files: iceoryx2 makes its
/// per-domain node counter (`*.global_mgmt`) readable and writable by everyone; every other
/// file it creates is its owner's only (docs/security.md). Every process does this once its
/// node exists, so the counter is open to others only between its creation and the first
/// process's next step.
fn private_shm(domain: &BusDomain) {
    use std::os::unix::fs::PermissionsExt;
    let Ok(entries) = std::fs::read_dir(super::SHM_DIR) else {
        return;
    };
    for e in entries.flatten() {
        if !e
            .file_name()
            .as_encoded_bytes()
            .starts_with(domain.prefix.as_bytes())
        {
            continue;
        }
        let Ok(meta) = e.metadata() else { continue };
        let mode = meta.permissions().mode();
        if mode & 0o077 != 0
            && let Err(err) =
                std::fs::set_permissions(e.path(), std::fs::Permissions::from_mode(mode & 0o700))
        {
            tracing::warn!(path = %e.path().display(), "cannot make a bus file private: {err}");
        }
    }
}

/// Largest encoded parameter vector, bytes: postcard of its sequence number and `MAX_MODULES`
/// entries, with margin.
const MAX_PARAMETER_BYTES: usize = crate::robot::MAX_MODULES * 32 + 32;

/// One process's connection to the run's bus.
pub struct Bus {
    node: Node<ipc::Service>,
    modules: usize,
    domain: BusDomain,
}

fn err<E: std::error::Error + Send + Sync + 'static>(service: &str) -> impl Fn(E) -> BusError + '_ {
    move |e| BusError::Open {
        service: service.to_string(),
        source: std::sync::Arc::new(e),
    }
}

impl Bus {
    /// Joins the domain as the run's process `process` (its node carries the process's name),
    /// and asks for a short scheduling slice for the calling thread ([`super::ask_short_slice`]).
    pub fn open_as(
        process: ProcessName,
        domain: &BusDomain,
        modules: usize,
    ) -> Result<Bus, BusError> {
        // Every process of a run is woken every tick: let it run as soon as it is woken.
        super::slice::ask_short_slice_or_log();
        Bus::open(&process.to_string(), domain, modules)
    }

    /// Creates this process's node `name` in `domain`, for a robot of `modules` modules.
    ///
    /// It leaves dead nodes alone: only the physics server removes them (in
    /// [`remove_dead_nodes`], while it waits for a tick's answers), so that a restarted process
    /// cannot remove a node that has just died before the server has seen it dead
    /// (docs/model.md, "Faults"). A dead predecessor's ports keep their places in the services
    /// until then; every service has spare places for that (`max_nodes`).
    pub fn open(name: &str, domain: &BusDomain, modules: usize) -> Result<Bus, BusError> {
        let config = domain_config(domain)?;
        let node_name = NodeName::new(name).map_err(|e| BusError::Node {
            node: name.to_string(),
            source: std::sync::Arc::new(e),
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| BusError::Node {
                node: name.to_string(),
                source: std::sync::Arc::new(e),
            })?;
        private_shm(domain);
        Ok(Bus {
            node,
            modules,
            domain: domain.clone(),
        })
    }

    /// The iceoryx2 node.
    pub fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }

    /// Every service admits all processes of the run plus spares (a restarted process may
    /// overlap its dead predecessor; an observer may join).
    fn max_nodes(&self) -> usize {
        self.modules + 6
    }

    fn service_name(name: &str) -> Result<ServiceName, BusError> {
        ServiceName::new(name).map_err(err(name))
    }

    fn pub_sub<T: std::fmt::Debug + ZeroCopySend + Copy + 'static>(
        &self,
        name: &str,
        publishers: usize,
        subscribers: usize,
        buffer: usize,
        history: usize,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>,
        BusError,
    > {
        self.node
            .service_builder(&Self::service_name(name)?)
            .publish_subscribe::<T>()
            .max_publishers(publishers)
            .max_subscribers(subscribers)
            .max_nodes(self.max_nodes())
            .subscriber_max_buffer_size(buffer)
            .history_size(history)
            .open_or_create()
            .map_err(err(name))
    }

    fn tick_service(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            ipc::Service,
            TickMessage,
            (),
        >,
        BusError,
    > {
        self.pub_sub::<TickMessage>(TICK, 2, self.modules + 4, 4, 0)
    }

    fn answer_service(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Answer, ()>,
        BusError,
    > {
        self.pub_sub::<Answer>(ANSWER, self.modules + 4, 2, 4 * (self.modules + 4), 0)
    }

    /// The two services of the tick barrier, ticks and answers; each is woken by its [`Bell`].
    #[allow(clippy::type_complexity)]
    fn barrier_services(
        &self,
    ) -> Result<
        (
            iceoryx2::service::port_factory::publish_subscribe::PortFactory<
                ipc::Service,
                TickMessage,
                (),
            >,
            iceoryx2::service::port_factory::publish_subscribe::PortFactory<
                ipc::Service,
                Answer,
                (),
            >,
        ),
        BusError,
    > {
        Ok((self.tick_service()?, self.answer_service()?))
    }

    /// The physics server's ports: tick publisher and the tick bells, answer subscriber and the
    /// answer bell.
    pub fn server_ports(
        &self,
    ) -> Result<(TickPublisher, TickBells, AnswerSubscriber, AnswerListener), BusError> {
        let (ticks, answers) = self.barrier_services()?;
        Ok((
            ticks.publisher_builder().create().map_err(port(TICK))?,
            TickBells {
                modules: Bell::open(&self.domain, BellName::Tick)?,
                master: Bell::open(&self.domain, BellName::Pose)?,
            },
            answers
                .subscriber_builder()
                .create()
                .map_err(port(ANSWER))?,
            Bell::open(&self.domain, BellName::Answer)?,
        ))
    }

    /// A participant's ports: tick subscriber and the tick bell it sleeps on (`bell`:
    /// [`BellName::Tick`] for a module, [`BellName::Pose`] for the master), answer publisher and
    /// the answer bell.
    pub fn participant_ports(
        &self,
        bell: BellName,
    ) -> Result<(TickSubscriber, TickBell, AnswerPublisher, AnswerNotifier), BusError> {
        let (ticks, answers) = self.barrier_services()?;
        Ok((
            ticks.subscriber_builder().create().map_err(port(TICK))?,
            Bell::open(&self.domain, bell)?,
            answers.publisher_builder().create().map_err(port(ANSWER))?,
            Bell::open(&self.domain, BellName::Answer)?,
        ))
    }

    /// The state service of module `module`. It keeps no history: a child that starts listening
    /// to it (re-routed around a dead module, or restarted) takes in the states sent from the
    /// tick after it subscribed, by the one rule both runners follow (`module_node::ModuleInbox`).
    fn state_service(
        &self,
        module: usize,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            ipc::Service,
            StateEnvelope,
            (),
        >,
        BusError,
    > {
        self.pub_sub::<StateEnvelope>(&state_service(module), 2, self.modules + 2, 8, 0)
    }

    /// The state publisher of module `module`.
    pub fn state_publisher(&self, module: usize) -> Result<StatePublisher, BusError> {
        let name = state_service(module);
        self.state_service(module)?
            .publisher_builder()
            .create()
            .map_err(port(&name))
    }

    /// A subscriber to the states of module `module`.
    pub fn state_subscriber(&self, module: usize) -> Result<StateSubscriber, BusError> {
        let name = state_service(module);
        self.state_service(module)?
            .subscriber_builder()
            .create()
            .map_err(port(&name))
    }

    fn topology_service(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<
            ipc::Service,
            TopologyMessage,
            (),
        >,
        BusError,
    > {
        self.node
            .service_builder(&Self::service_name(TOPOLOGY)?)
            .publish_subscribe::<TopologyMessage>()
            .max_publishers(2)
            .max_subscribers(self.modules + 4)
            .max_nodes(self.max_nodes())
            .subscriber_max_buffer_size(8)
            .history_size(1)
            .open_or_create()
            .map_err(err(TOPOLOGY))
    }

    /// The master's topology publisher.
    pub fn topology_publisher(&self) -> Result<TopologyPublisher, BusError> {
        self.topology_service()?
            .publisher_builder()
            .create()
            .map_err(port(TOPOLOGY))
    }

    /// A module's topology subscriber.
    pub fn topology_subscriber(&self) -> Result<TopologySubscriber, BusError> {
        self.topology_service()?
            .subscriber_builder()
            .create()
            .map_err(port(TOPOLOGY))
    }

    fn parameter_service(
        &self,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, [u8], Header>,
        BusError,
    > {
        self.node
            .service_builder(&Self::service_name(PARAMETERS)?)
            .publish_subscribe::<[u8]>()
            .user_header::<Header>()
            .max_publishers(2)
            .max_subscribers(self.modules + 4)
            .max_nodes(self.max_nodes())
            .subscriber_max_buffer_size(8)
            .history_size(1)
            .open_or_create()
            .map_err(err(PARAMETERS))
    }

    /// The master's parameter publisher.
    pub fn parameter_publisher(&self) -> Result<ParameterPublisher, BusError> {
        self.parameter_service()?
            .publisher_builder()
            .initial_max_slice_len(MAX_PARAMETER_BYTES)
            .create()
            .map_err(port(PARAMETERS))
    }

    /// A module's parameter subscriber.
    pub fn parameter_subscriber(&self) -> Result<ParameterSubscriber, BusError> {
        self.parameter_service()?
            .subscriber_builder()
            .create()
            .map_err(port(PARAMETERS))
    }
}

/// Hands the master's latest vector and topology (the services' history) to the processes that
/// subscribed since the master's last send: iceoryx2 delivers a publisher's history to a new
/// subscriber only at a send or here. The master calls it every tick, so that a restarted module
/// has them before its start tick.
pub fn reach_new_subscribers(
    parameters: &ParameterPublisher,
    topology: &TopologyPublisher,
) -> Result<(), BusError> {
    parameters
        .update_connections()
        .map_err(BusError::send(PARAMETERS))?;
    topology
        .update_connections()
        .map_err(BusError::send(TOPOLOGY))
}

fn port<E: std::error::Error + Send + Sync + 'static>(
    service: &str,
) -> impl Fn(E) -> BusError + '_ {
    move |e| BusError::Port {
        service: service.to_string(),
        source: std::sync::Arc::new(e),
    }
}

/// Name of the tick service.
pub const TICK: &str = "yamor/tick";
/// Name of the answer service.
pub const ANSWER: &str = "yamor/answer";
/// Name of the topology service.
pub const TOPOLOGY: &str = "yamor/topology";
/// Name of the parameter service.
pub const PARAMETERS: &str = "yamor/parameters";

/// Name of module `module`'s state service.
pub fn state_service(module: usize) -> String {
    format!("yamor/state/{module}")
}

/// Encodes one message of the master's broadcast for the parameter service.
pub fn encode_parameters(message: &MasterBroadcast) -> Result<Vec<u8>, BusError> {
    postcard::to_allocvec(message).map_err(BusError::send(PARAMETERS))
}

/// Decodes one message of the master's broadcast; `None` when the bytes are not one, or carry a
/// fitness no master sends ([`crate::message::FitnessMessage::check`]).
pub fn decode_parameters(bytes: &[u8]) -> Option<MasterBroadcast> {
    let message: MasterBroadcast = postcard::from_bytes(bytes).ok()?;
    match message.fitness.map(|f| f.check()) {
        Some(Err(_)) => None,
        _ => Some(message),
    }
}

#[cfg(test)]
mod tests;
