# localize/eval (camploc::eval) and the camploc eval commands.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.eval_topo_help COMMAND camploc eval topo --help)
    set_tests_properties(cli.eval_topo_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "-border.csv.*NAME\\[:WEIGHT\\]\\+.*--bic.*--lda.*--likelihood-scale.*--transition-variance.*--edge-tolerance")
    add_test(NAME cli.eval_vpr_help COMMAND camploc eval vpr --help)
    set_tests_properties(cli.eval_vpr_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--dataset.*--winter-reference.*--place-size.*--local-contrast.*--pr-png.*--frames-csv")
endif()
