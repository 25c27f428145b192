# snakemake --profile config/profiles/local all
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: true
