# Parameters of the PF node suite for the humanoid's continuous task nao_reach: raise the right hand above the head and hold it
# (oscillator motions, parameter vectors found by CMA-ES on the learner's own nominal robot) (ROS 2 YAML format).
# ros2 run pf_ros learner --ros-args --params-file config/nao_reach.yaml
# pf-learner --ros-args --params-file config/nao_reach.yaml -p seed:=3   (no ROS: dds backend)
# Keys as rcl reads them: /**/learner is the node named learner in any namespace (ros2 launch
# ... namespace:=/s1, -r __ns:=/s1); a node run under another name (-r __node:=executor2) takes
# only a key of its own name, so give it its task with -p task:=... or a section of its own.
/**/learner:
  ros__parameters:
    task: nao_reach        # must match the executor's task
    competence: 0.25       # M_A, the user competence the learner assumes; 0.0: learn it
    prior: auto            # latent law of w: auto (skewed for time shares, else heavy_tailed) | skewed | heavy_tailed | sphere | mixture
    smoothness: [0.0, 4.0, 16.0]  # diffusion scales over the state graph, learned; [0.0] = off
    n_samples: 2000        # weighted posterior samples of w
    mcmc_steps: 20         # Metropolis moves per rejuvenation (when ESS < n_samples / 2)
    mcmc_budget: 1.5e+7    # answer likelihoods per rejuvenation; past it, fewer moves, then fewer samples moved
    lapse: 0.01            # probability that an answer is a random slip
    restarts: 3            # EUS_NL query-sequence restarts (paper: 10)
    max_steps: 10          # steps per sequence; it also stops at its first step without gain
    pool: 0                # > restarts: score this many posterior draws to start the sequences
    draws: 32              # ids/kg: optimal policies of this many more posterior draws join the candidates (those that may beat the best so far); 0: off
    learn_moves: true      # every demonstration's (s, a, s') moves refine the learner's model
    pool_slips: true       # each move's slip rate shrunk toward its action's elsewhere
    centred: true          # time-share features: w has no part along the all-ones direction (no answer sees it)
    goals: 0.0            # share of the prior on goals (a region of up to 4 states valued alike, or a state with graded neighbours); 0: none
    reach_weighted: true   # time-share features: scale up the prior weight of states the robot can spend less than half the horizon in (far goals as likely as near)
    plateau_goals: 0       # ids/kg selection: once the best so far has stood for this many answers, the goals of the places no demonstration has held for a fifth of its time (less where a run cannot hold them long) join the candidates (0: off)
    selection: auto        # the query among the PF sequences' points: eus_nl (highest EUS_NL, the paper), ids (information-directed), kg (knowledge gradient) or auto (ids where the optimiser is exact: tabular worlds)
    seed: 0                # learner random seed
    session_dir: ""        # folder of the durable session (SQLite); "" keeps it in memory
    override_session: false  # resume a stored session although its parameters differ
    demonstration_timeout_s: 60.0  # re-send a candidate (to the next executor) after this; 0: never
    optimiser: nao_reach_cmaes  # plugin with the learner's own model: the nominal robot (100 Hz)
    optimiser_options: "{budget: 24, processes: 2}"  # rollouts per optimise call; worker processes
/**/executor:
  ros__parameters:
    task: nao_reach        # gridworld | cartpole | bicycle | nao_lattice13 | nao_lattice20 | nao_reach | nao_wave | nao_balance
    target: ""             # continuous tasks have one target, their hidden utility: leave empty
    seed: 0                # world random seed (each motion's start phase)
    n_triplets: 1000       # discrete worlds only (a continuous world sends no triplets)
    success_tolerance: 0.05  # within this of the recorded optimum (0..1 scale) = success
    render_dir: ""         # "" = off; else each demonstration is written as render_dir/policy_<id>.gif
    learner: learner       # the node whose status confirms a candidate before it runs
/**/feedback:
  ros__parameters:
    mode: scripted         # scripted (reads /pf/score) | topic (/pf/feedback text) | terminal
    competence: 0.25       # M_E of the scripted user
    seed: 0                # scripted user random seed
    learner: learner       # the node whose status confirms a query (terminal: acknowledges answers)
    quit_wait_s: 15.0      # terminal mode: how long quitting waits for an answer in flight
    render_dir: ""         # terminal mode: the executor's render_dir (the GIFs to show)
