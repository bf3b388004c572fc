samara_add_test(campaign_plan_test SOURCES plan_test.cc LIBS samara::campaign)
