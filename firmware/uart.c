#include "uart.h"

#include <avr/interrupt.h>
#include <avr/io.h>

#include "board.h"
#include <util/setbaud.h>

/* Queue sizes are powers of two: the indices wrap by masking. */
#define RX_SIZE 32u
#define TX_SIZE 32u

static volatile uint8_t rx_buffer[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static volatile uint8_t tx_buffer[TX_SIZE];
static volatile uint8_t tx_head, tx_tail;

void uart_init(void) {
  UBRRH = UBRRH_VALUE; /* URSEL clear: this write goes to UBRRH */
  UBRRL = UBRRL_VALUE;
#if USE_2X
  UCSRA = _BV(U2X);
#else
  UCSRA = 0;
#endif
  /* UCSRC keeps its reset value 0x86: 8 data bits, no parity, 1 stop bit. */
  UCSRB = _BV(RXEN) | _BV(TXEN) | _BV(RXCIE);
}

ISR(USART_RXC_vect) {
  const uint8_t byte = UDR;
  const uint8_t next = (uint8_t)((rx_head + 1u) & (RX_SIZE - 1u));
  if (next == rx_tail) return; /* full: the byte is lost, the decoder resynchronises */
  rx_buffer[rx_head] = byte;
  rx_head = next;
}

ISR(USART_UDRE_vect) {
  if (tx_tail == tx_head) {
    UCSRB &= (uint8_t)~_BV(UDRIE);
    return;
  }
  UDR = tx_buffer[tx_tail];
  tx_tail = (uint8_t)((tx_tail + 1u) & (TX_SIZE - 1u));
}

uint8_t uart_receive(uint8_t* byte) {
  const uint8_t tail = rx_tail;
  if (tail == rx_head) return 0;
  *byte = rx_buffer[tail];
  rx_tail = (uint8_t)((tail + 1u) & (RX_SIZE - 1u));
  return 1;
}

uint8_t uart_pending(void) { return rx_tail != rx_head; }

uint8_t uart_send(const uint8_t* bytes, uint8_t n) {
  const uint8_t used = (uint8_t)((tx_head - tx_tail) & (TX_SIZE - 1u));
  if ((uint8_t)(TX_SIZE - 1u - used) < n) return 0;
  uint8_t head = tx_head;
  for (uint8_t i = 0; i < n; ++i) {
    tx_buffer[head] = bytes[i];
    head = (uint8_t)((head + 1u) & (TX_SIZE - 1u));
  }
  tx_head = head;
  UCSRB |= _BV(UDRIE);
  return 1;
}
