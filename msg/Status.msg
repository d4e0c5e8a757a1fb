# Published on /overtAttention/mode: the active attention mode and its progress value.
# value: disabled 0; social and location -1 (social 2 while a visitor is engaged);
# scanning 1 (2 while a visitor with mutual gaze is seen); seeking 1 working, 2 success, 3 failure.
string      state
int64       value
