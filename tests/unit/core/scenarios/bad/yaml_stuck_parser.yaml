# expect-key: YAML syntax error
# expect-line: 5
# expect-text: unexpected ','
# yaml-cpp 0.7's LoadAll looped forever, allocating, on this stream (found by fuzz_sweep).
,&N
