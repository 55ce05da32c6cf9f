talker: 5
