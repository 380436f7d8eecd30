$schema: "https://json-schema.org/draft/2020-12/schema"
title: swarmcore workflow config
description: >
  The config of the workflow that regenerates the tables and figures of Li & Tan's two-stage
  imitation learning paper (DESIGN.md §5-6). config/config.yaml holds every key at the default
  scale; config/smoke.yaml and config/paper.yaml hold only the keys that differ. A key that is
  not listed here, or a value outside its range, stops the workflow before any job runs.
type: object
additionalProperties: false
required: [seed, strategies, strategy_params, maps, runs_per_map, max_iters, workers, defaults,
           obstacles, sweeps]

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
      and evolve stages. 1 to 16 distinct ids of lower-case letters, digits and underscores.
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
      'strategies', and each parameter one the strategy takes (checked when the workflow is
      parsed against the strategy's own list); values are numbers or booleans.
    type: object
    maxProperties: 16
    propertyNames:
      pattern: "^[a-z][a-z0-9_]{0,31}$"
    additionalProperties:
      type: object
      maxProperties: 64
      propertyNames:
        pattern: "^[A-Za-z_][A-Za-z0-9_]{0,63}$"
      additionalProperties:
        type: [number, boolean]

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

  obstacles:
    description: >
      Obstacle cells (1 x 1) in the environment with obstacles (Figs. 8 and 9); the paper
      uses 100. Range 0 to 100000.
    type: integer
    minimum: 0
    maximum: 100000

  sweeps:
    description: The settings of each of the paper's sweeps (§5.2-5.4).
    type: object
    additionalProperties: false
    required: [population, targets, collect]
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
