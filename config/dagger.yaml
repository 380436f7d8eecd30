# yaml-language-server: $schema=../workflow/schemas/config.schema.yaml
# Beyond the paper: RNSD (DAgger on RNS's own states, docs/dagger.md) beside the paper's seven
# strategies, in every table, figure and rank-sum test. An overlay on config/config.yaml:
#   snakemake --cores 2 --configfile config/dagger.yaml -- dagger table4
strategies: [pfsms, rpso, arpso, iges, tfs, rns, rnse, rnsd]
