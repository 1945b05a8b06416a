# quadcrust::layout — surface domains, cross fields, dual loops, embedding (issues [L1]-[L3], [P]).
# No sources yet: an interface target so that the dependency chain geodesy <- layout is final.
add_library(quadcrust_layout INTERFACE)
add_library(quadcrust::layout ALIAS quadcrust_layout)
target_link_libraries(quadcrust_layout INTERFACE quadcrust::geodesy)
