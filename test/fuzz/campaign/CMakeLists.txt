# Campaign and HIL plans (lib/campaign/plan.h). Seeds:
# test/fuzz/corpus/campaign_plan/ (the shipped plans, geometry inlined).
samara_add_fuzzer(campaign_plan SOURCES fuzz_campaign_plan.cc LIBS samara::campaign)
