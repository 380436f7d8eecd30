$schema: "https://json-schema.org/draft/2020-12/schema"
title: swarmcore workflow config
description: >
  The config of the workflow that regenerates the tables and figures of Li & Tan's two-stage
  imitation learning paper (docs/design.md §5-6). config/config.yaml holds every key at the default
  scale; config/smoke.yaml and config/paper.yaml hold only the keys that differ. A key that is
  not listed here, or a value outside its range, stops the workflow before any job runs.
type: object
additionalProperties: false
required: [seed, strategies, strategy_params, maps, runs_per_map, max_iters, workers, defaults,
           grid_spacing, obstacles, sweeps, dataset, train, table3, select, evolve, heldout,
           dagger]

$defs:
  settings:
    description: the settings of a sweep, each once (at least two, for the slopes)
    type: array
    minItems: 2
    maxItems: 64
    uniqueItems: true

properties:
  seed:
    description: >
      Base seed of every random number (maps, obstacles and every run's stream, swarmcore.rng);
      every cell of every sweep uses it, so all strategies and settings share their maps.
      Range 0 to 2**32 - 1.
    type: integer
    minimum: 0
    maximum: 4294967295

  strategies:
    description: >
      Strategies in the sweeps, by swarmcore id (swarmcore.strategies.REGISTRY, checked when the
      workflow is parsed); each adds its column to Tables 4-6 and its curve to the figures. The
      paper's seven are rpso, arpso, iges, tfs, pfsms, rns and rnse; rns and rnse need the train
      and evolve stages; rnsd, beyond the paper, the dagger stage (config/dagger.yaml). 1 to 16 distinct ids of lower-case letters, digits and underscores.
    type: array
    minItems: 1
    maxItems: 16
    uniqueItems: true
    items:
      type: string
      pattern: "^[a-z][a-z0-9_]{0,31}$"

  strategy_params:
    description: >
      Per-strategy parameter overrides, {strategy id: {parameter: value}}; a strategy not named
      here runs with its defaults (the paper's §5.1 values). The strategy must be in
      'strategies' (checked when the workflow is parsed); each parameter has its range here.
      The learned strategies take none.
    type: object
    additionalProperties: false
    properties:
      pfsms:
        description: pfsms's parameters (swarmcore.strategies.pfsms)
        type: object
        additionalProperties: false
        properties:
          p_ini: {description: "base of rule 4's probability of keeping the state, p_ini ** (t + 1); 0 to 1", type: number, minimum: 0, maximum: 1}
          w: {description: "weight of the history's direction in the search heading; 0 to 100", type: number, minimum: 0, maximum: 100}
          t_b: {description: "neighbour count above which a robot may diffuse (rule 5); 0 to 10000", type: number, minimum: 0, maximum: 10000}
      rpso:
        description: rpso's parameters (swarmcore.strategies.rpso)
        type: object
        additionalProperties: false
        properties:
          w: {description: "inertia weight; 0 to 100", type: number, minimum: 0, maximum: 100}
          c1: {description: "weight of the personal best; 0 to 100", type: number, minimum: 0, maximum: 100}
          c2: {description: "weight of the neighbourhood best; 0 to 100", type: number, minimum: 0, maximum: 100}
          c3: {description: "weight of the random term; 0 to 100", type: number, minimum: 0, maximum: 100}
          random_scale: {description: "length of the random term's vector; 0 to 1000", type: number, minimum: 0, maximum: 1000}
          per_axis: {description: "draw r1 and r2 per axis (true) or once per robot", type: boolean}
      arpso:
        description: arpso's parameters (swarmcore.strategies.arpso)
        type: object
        additionalProperties: false
        properties:
          w_ini: {description: "initial inertia weight; 0 to 100", type: number, minimum: 0, maximum: 100}
          c1: {description: "weight of the personal best; 0 to 100", type: number, minimum: 0, maximum: 100}
          c2: {description: "weight of the neighbourhood best; 0 to 100", type: number, minimum: 0, maximum: 100}
          alpha: {description: "weight of the adaptive inertia's first term; 0 to 1", type: number, minimum: 0, maximum: 1}
          beta: {description: "weight of the adaptive inertia's second term; 0 to 1", type: number, minimum: 0, maximum: 1}
          c3: {description: "weight of the random term; 0 to 100", type: number, minimum: 0, maximum: 100}
          random_scale: {description: "length of the random term's vector; 0 to 1000", type: number, minimum: 0, maximum: 1000}
          per_axis: {description: "draw r1 and r2 per axis (true) or once per robot", type: boolean}
      iges:
        description: iges's parameters (swarmcore.strategies.iges)
        type: object
        additionalProperties: false
        properties:
          size: {description: "group size above which a group explodes (§5.1: 5); 1 to 10000", type: integer, minimum: 1, maximum: 10000}
          inertia: {description: "weight of the last heading; 0 to 100", type: number, minimum: 0, maximum: 100}
          noise: {description: "weight of the random unit vector; 0 to 100", type: number, minimum: 0, maximum: 100}
      tfs:
        description: tfs's parameters (swarmcore.strategies.tfs)
        type: object
        additionalProperties: false
        properties:
          side: {description: "side of the team's triangular formation, above 0 and at most 1000", type: number, exclusiveMinimum: 0, maximum: 1000}
          diffusion_iters: {description: "iterations of the first diffusion stage; 0 to 100000", type: integer, minimum: 0, maximum: 100000}
          rediffusion_iters: {description: "iterations of each later diffusion stage; 0 to 100000", type: integer, minimum: 0, maximum: 100000}
          jitter: {description: "half-width of the diffusion's heading jitter, in radians; 0 to 3.15", type: number, minimum: 0, maximum: 3.15}
          inertia: {description: "weight of the last heading; 0 to 100", type: number, minimum: 0, maximum: 100}

  maps:
    description: >
      Maps per sweep cell (each map fixes the targets and obstacles); the paper uses 40.
      Range 1 to 10000.
    type: integer
    minimum: 1
    maximum: 10000

  runs_per_map:
    description: >
      Runs per map in a sweep cell (the runs on one map differ in the robots' random numbers);
      the paper uses 25. Range 1 to 10000.
    type: integer
    minimum: 1
    maximum: 10000

  max_iters:
    description: >
      Iteration cap of an episode; an episode that reaches it is censored, counted in the
      tables' 'censored' column and enters mI at the cap. Range 1 to 1000000.
    type: integer
    minimum: 1
    maximum: 1000000

  workers:
    description: >
      Worker processes of one simulation job, the simulation rules' 'threads' (Snakemake gives
      a job at most --cores). Results do not depend on it, so changing it reruns nothing.
      Range 1 to 256.
    type: integer
    minimum: 1
    maximum: 256

  defaults:
    description: The world when a quantity is not the swept one (paper §5).
    type: object
    additionalProperties: false
    required: [robots, targets, collect]
    properties:
      robots:
        description: Population N outside the population sweeps; the paper uses 50. Range 1 to 10000.
        type: integer
        minimum: 1
        maximum: 10000
      targets:
        description: Targets M outside the target sweep; the paper uses 10. Range 1 to 1000.
        type: integer
        minimum: 1
        maximum: 1000
      collect:
        description: >
          Collection times (units of work a target needs) outside the collection sweep; the
          paper uses 10. Range 1 to 1000.
        type: integer
        minimum: 1
        maximum: 1000

  grid_spacing:
    description: >
      Spacing of the start grid of every episode, the data set's included (Fig. 2; the paper
      gives none). Range 0 to 50.
    type: number
    minimum: 0
    maximum: 50

  obstacles:
    description: >
      Obstacle cells (1 x 1) in the environment with obstacles (Figs. 8 and 9); the paper
      uses 100. Range 0 to 100000.
    type: integer
    minimum: 0
    maximum: 100000

  sweeps:
    description: >
      The settings of each of the paper's sweeps (§5.2-5.4), and of the sweeps beyond it
      (obstacle_count, obstacle_push, obstacle_lookahead).
    type: object
    additionalProperties: false
    required: [population, targets, collect, obstacle_count, obstacle_push, obstacle_lookahead]
    properties:
      population:
        description: >
          Populations of the population sweeps (Table 4, Figs. 6 and 7; with obstacles, Fig. 9);
          the paper's are 25 to 200 in steps of 25. Each 1 to 10000.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: integer, minimum: 1, maximum: 10000}
      targets:
        description: >
          Numbers of targets of the target sweep (Table 5, Figs. 10-12); the paper's are
          1, 5, 10, 15, 20, 30, 40, 50. Each 1 to 1000.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: integer, minimum: 1, maximum: 1000}
      collect:
        description: >
          Collection times of the collection sweep (Table 6, Figs. 13-15); the paper's are
          1, 5, 10, 15, 20, 30, 40, 50. Each 1 to 1000.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: integer, minimum: 1, maximum: 1000}
      obstacle_count:
        description: >
          Beyond the paper (target obstacle_count, not in `all`): numbers of 1 x 1 obstacles
          at the default world (50 robots, 10 targets), each cell against the same episodes
          without obstacles. Each 0 to 100000.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: integer, minimum: 0, maximum: 100000}
      obstacle_push:
        description: >
          Beyond the paper (target obstacle_push, not in `all`): sizes of the perpendicular
          avoidance push (swarmcore.world.World.obstacle_push, 1.5 by default) at Fig. 9's
          obstacles and 50 robots, each cell against the same episodes without obstacles.
          Each above 0 and at most 100.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
      obstacle_lookahead:
        description: >
          Beyond the paper (target obstacle_lookahead, not in `all`): how many steps ahead the
          avoidance rule tests for an obstacle (swarmcore.world.World.obstacle_lookahead, 1 by
          default: the step itself), at Fig. 9's obstacles and 50 robots, each cell against
          the same episodes without obstacles. Each 1 to 100.
        allOf: [{$ref: "#/$defs/settings"}]
        items: {type: number, minimum: 1, maximum: 100}

  dataset:
    description: >
      Stage 1's behaviour data set (paper §4.2.1, swarmcore.dataset.build_dataset): PFSMS
      episodes at 50 robots and 10 targets on maps of their own seed, (iteration, robot)
      pairs sampled uniformly, balanced, split 3:1:1 by map.
    type: object
    additionalProperties: false
    required: [seed, samples, share, balance, per_episode, first_samples, first_robots]
    properties:
      seed:
        description: >
          Seed of the data set's maps, runs, sampling and split. It must differ from 'seed'
          so that no network is scored on a map it was trained on. Range 0 to 2**32 - 1.
        type: integer
        minimum: 0
        maximum: 4294967295
      samples:
        description: Size of the balanced set (the paper's 1.5 million). Range 100 to 100000000.
        type: integer
        minimum: 100
        maximum: 100000000
      share:
        description: >
          Share of "search state and fitness > 0" samples after balancing (the paper: about
          1/2, from about 1/5 raw). Range 0.01 to 0.99.
        type: number
        minimum: 0.01
        maximum: 0.99
      balance:
        description: >
          How the share is reached: subsample (a uniform subset of each kind, no sample twice)
          or oversample (every search sample, repeated evenly; fewer episodes).
        enum: [subsample, oversample]
      per_episode:
        description: (iteration, robot) pairs drawn per episode. Range 1 to 9950.
        type: integer
        minimum: 1
        maximum: 9950
      first_samples:
        description: >
          Beyond the paper: first decisions (iteration 1) from start grids of the first_robots
          populations added to the training split, shared evenly among them; 0 adds none.
          Range 0 to 10000000.
        type: integer
        minimum: 0
        maximum: 10000000
      first_robots:
        description: >
          Populations whose start grids give the first decisions, each once. Range 1 to 10000
          each; at least one.
        type: array
        minItems: 1
        maxItems: 64
        uniqueItems: true
        items: {type: integer, minimum: 1, maximum: 10000}

  train:
    description: >
      Stage 1's trainings (paper §4.2.2-4.2.3, swarmcore.training): 'networks' seeds of each
      of 'types'; 'config' holds swarmcore.nets.TrainConfig fields (checked when the workflow
      is parsed); a field not given takes the paper's value.
    type: object
    additionalProperties: false
    required: [types, networks, threads, group, device, config]
    properties:
      types:
        description: Network types (§4.2.3), each once.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [ReLU_NoSAE, ReLU_SAE, SeLU_NoSAE, SeLU_SAE]
      networks:
        description: Networks (seeds 0..networks-1) per type; the paper trains 10. Range 1 to 100.
        type: integer
        minimum: 1
        maximum: 100
      threads:
        description: >
          torch threads of one training job (its 'threads'); results do not depend on it on
          the CPU. Range 1 to 64.
        type: integer
        minimum: 1
        maximum: 64
      group:
        description: >
          Which networks share a training job: network (one job each), type (a type's
          networks as one batched ensemble), all (every network in one job, type after type).
          The weights do not depend on it.
        enum: [network, type, all]
      device:
        description: >
          Where the trainings run: cpu, or cuda (torch's first GPU; other last bits than the
          CPU's, so part of the trainings' keys).
        enum: [cpu, cuda]
      config:
        description: >
          TrainConfig fields: max_steps, batch, lr_max, lr_min, lr_decay, eval_every, patience,
          sae_steps, heading_scale, heading_error, heading_frame (swarmcore/recipe.py documents
          each).
        type: object
        propertyNames:
          pattern: "^[a-z][a-z_]{0,31}$"
        additionalProperties:
          type: [number, string, "null"]

  table3:
    description: >
      Episodes with which every network is simulated for Table 3 and the choice of RNS (50
      robots, 10 targets); the paper uses 3000.
    type: object
    additionalProperties: false
    required: [seed, maps, runs_per_map]
    properties:
      seed:
        description: >
          Seed of their maps and runs, one of their own: RNS is the network that scores best
          on them, and a winner scored on the sweeps' own episodes would carry that choice's
          luck into Table 4's cells (docs/evolution.md §3.7). Range 0 to 2**32 - 1.
        type: integer
        minimum: 0
        maximum: 4294967295
      maps: {type: integer, minimum: 1, maximum: 10000, description: Maps. Range 1 to 10000.}
      runs_per_map:
        type: integer
        minimum: 1
        maximum: 10000
        description: Runs per map. Range 1 to 10000.

  select:
    description: The network type RNS is chosen from (the paper's ReLU_NoSAE, §4.2.4).
    enum: [ReLU_NoSAE, ReLU_SAE, SeLU_NoSAE, SeLU_SAE]

  evolve:
    description: >
      Stage 2 (paper §4.3, swarmcore.learning.evolve): the last layer of RNS (258 values)
      optimised against mean iterations on fitness episodes; the first optimiser's result is
      RNSE.
    type: object
    additionalProperties: false
    required: [optimisers, protocol, race, generations, sparks, amplitude, sigma, seed, fitness, remeasure]
    properties:
      protocol:
        description: >
          How candidates are measured (docs/evolution.md §3). fixed, the paper's reading: every
          candidate on the same fitness episodes, the incumbent never re-measured. resampled,
          beyond the paper: each generation's sparks on fresh episodes of the fitness seed, and
          the best of them accepted only if it beats the firework on further fresh episodes
          that both run; sep-CMA-ES measures its mean beside each generation and returns the
          final mean. raced, beyond the paper: as resampled, but the best race.challengers
          candidates race the firework on race.blocks fresh blocks; sep-CMA-ES measures its
          population and mean on as many blocks as the same budget pays for.
        enum: [fixed, resampled, raced]
      race:
        description: >
          The raced protocol's confirmation (docs/evolution.md §3.6); ignored by the others.
        type: object
        additionalProperties: false
        required: [challengers, blocks]
        properties:
          challengers: {type: integer, minimum: 1, maximum: 1000, description: "Candidates that race the firework (at most sparks + 1)."}
          blocks: {type: integer, minimum: 1, maximum: 10000, description: Fresh fitness blocks of the race.}
      optimisers:
        description: >
          gfwa (the paper's) and, beyond the paper, sep-cma (pycma's separable CMA-ES with the
          same budget, population sparks + 1, sigma0 = amplitude). The first makes RNSE.
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [gfwa, sep-cma]}
      generations:
        description: >
          Generations; the budget is 1 + generations x (sparks + 1) evaluations under the fixed
          protocol, 2 + generations x (sparks + 3) under resampled, 1 + generations x (sparks +
          1 + (challengers + 1) x blocks) + blocks under raced. Range 1 to 100000.
        type: integer
        minimum: 1
        maximum: 100000
      sparks:
        description: GFWA's sparks per generation (the paper's 11). Range 2 to 1000.
        type: integer
        minimum: 2
        maximum: 1000
      amplitude:
        description: GFWA's initial explosion amplitude (the paper's 3e-3). Range (0, 10].
        type: number
        exclusiveMinimum: 0
        maximum: 10
      sigma:
        description: GFWA's share of best and worst sparks in the guiding vector (0.2). Range (0, 0.5].
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
      seed:
        description: The optimiser's own random seed. Range 0 to 2**32 - 1.
        type: integer
        minimum: 0
        maximum: 4294967295
      fitness:
        description: >
          The fitness episodes: under the fixed protocol the same for every candidate of the
          run, under resampled a new block of this size for every measurement. Their seed
          must differ from 'seed' (the sweeps' maps), where RNSE is measured.
        type: object
        additionalProperties: false
        required: [seed, maps, runs_per_map]
        properties:
          seed: {type: integer, minimum: 0, maximum: 4294967295, description: Seed of the fitness maps and runs.}
          maps: {type: integer, minimum: 1, maximum: 10000, description: Maps (the paper's 40).}
          runs_per_map: {type: integer, minimum: 1, maximum: 10000, description: Runs per map (the paper's 25).}
      remeasure:
        description: >
          The incumbent re-measured on fresh episodes (the maps of 'seed') at 'points'
          generations spread over the run, the first and the last included (Fig. 5).
        type: object
        additionalProperties: false
        required: [maps, runs_per_map, points]
        properties:
          maps: {type: integer, minimum: 2, maximum: 10000, description: "Maps (at least 2: the interval is clustered by map)."}
          runs_per_map: {type: integer, minimum: 1, maximum: 10000, description: Runs per map.}
          points: {type: integer, minimum: 2, maximum: 1000, description: Generations re-measured.}

  heldout:
    description: >
      Beyond the paper (target heldout, not in `all`): Table 4's populations (sweeps.population)
      on the maps of a seed of their own, which no stage and no choice of the training recipe
      ever scored a network on, with the rank-sum tests of RNS and RNSE.
    type: object
    additionalProperties: false
    required: [seed, strategies]
    properties:
      seed:
        description: >
          Seed of the held-out maps and runs; one that no other key of the config uses.
          Range 0 to 2**32 - 1.
        type: integer
        minimum: 0
        maximum: 4294967295
      strategies:
        description: >
          The strategies run on the held-out maps, of those in `strategies` (the others in
          this list are skipped: config/dagger.yaml's rnsd joins when it is configured).
          1 to 16 distinct ids.
        type: array
        minItems: 1
        maxItems: 16
        uniqueItems: true
        items:
          type: string
          pattern: "^[a-z][a-z0-9_]{0,31}$"

  dagger:
    description: >
      Beyond the paper (swarmcore.learning.dagger, docs/dagger.md; target dagger, not in
      `all`): RNS trained on the states it visits itself, labelled with PFSMS's decisions
      (DAgger, Ross, Gordon and Bagnell 2011); the result is the strategy rnsd (RNSD). Each
      round simulates the current network on the data set's training maps, adds 'samples'
      labelled states balanced as the data set's, and trains on the aggregate.
    type: object
    additionalProperties: false
    required: [rounds, samples, per_episode, mode, steps, threads, seed, evaluation]
    properties:
      rounds: {type: integer, minimum: 1, maximum: 100, description: Rounds. Range 1 to 100.}
      samples:
        description: Labelled states added a round, after balancing. Range 1 to 10000000.
        type: integer
        minimum: 1
        maximum: 10000000
      per_episode:
        description: >
          (iteration, robot) pairs drawn per visited episode, as the data set's per_episode
          (more per episode: fewer episodes to simulate, more alike samples). Range 1 to 9950
          (50 robots x 199 iterations at most).
        type: integer
        minimum: 1
        maximum: 9950
      mode:
        description: >
          finetune: the current network trained on for 'steps' steps, Eq. 3's rate carried on
          from where stage 1's schedule ended; retrain: stage 1's recipe afresh on the
          aggregate each round (its full train.config.max_steps).
        enum: [finetune, retrain]
      steps:
        description: Fine-tuning steps a round (mode finetune). Range 0 to 10000000.
        type: integer
        minimum: 0
        maximum: 10000000
      threads:
        description: >
          torch threads of the stage's trainings (retraining or fine-tuning), fixed by the
          config and part of the key, not taken from the cores: MKL's reproducibility assumes
          a fixed count. Range 1 to 256.
        type: integer
        minimum: 1
        maximum: 256
      seed:
        description: Seed of the fine-tunings' batches and dropout masks. Range 0 to 2**32 - 1.
        type: integer
        minimum: 0
        maximum: 4294967295
      evaluation:
        description: >
          The episodes every network of the run is measured on (mI with its 95% interval, the
          disagreement with PFSMS): maps of 'seed' that no sweep runs (those after the sweeps'
          'maps'), since RNS was chosen on the sweeps' own; no choice is made on them.
        type: object
        additionalProperties: false
        required: [maps, runs_per_map]
        properties:
          maps: {type: integer, minimum: 2, maximum: 10000, description: "Maps (at least 2: the interval is clustered by map)."}
          runs_per_map: {type: integer, minimum: 1, maximum: 10000, description: Runs per map.}
