# skyhook_preview: PROVISIONAL, not tuned: skyhook's tuned gains and no feed-forward (c_ff 0, the law
# is then skyhook) until scripts/tune_baselines.py --controllers skyhook_preview rewrites this file.
name: skyhook_preview
c_sky_nspm: 1500.0
min_firmness: 0.0
c_ff_nspm: 0.0
